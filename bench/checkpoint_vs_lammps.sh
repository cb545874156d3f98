#!/usr/bin/env bash
# Checkpoint size and speed: Chute (bench_checkpoint) beside LAMMPS write_restart /
# read_restart, for the same particle count and contact structure.
#
#   bench/checkpoint_vs_lammps.sh [N] [BUILD_DIR]
#
# N defaults to 1000000, BUILD_DIR to ./build. LAMMPS gets N (rounded up to a full lattice)
# unit spheres on a simple cubic lattice of spacing 0.99, so every sphere touches its six
# lattice neighbours: three contact histories per particle, as in Chute's benchmark state.
# The contact law is the paper's (pair granular, linear_history), run for one step so the
# histories exist. LAMMPS does not fsync a restart; "write+fsync" adds `sync FILE`, which is
# what Chute's write always includes. Reads are from the page cache for both.
set -euo pipefail

N=${1:-1000000}
BUILD_DIR=${2:-build}
BENCH="$BUILD_DIR/bench/bench_checkpoint"
LMP=${LMP:-lmp}

[[ -x "$BENCH" ]] || { echo "no $BENCH: build the bench_checkpoint target first" >&2; exit 1; }
command -v "$LMP" >/dev/null || { echo "no LAMMPS binary '$LMP' (Debian package lammps)" >&2; exit 1; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/chute-vs-lammps-XXXXXX")
trap 'rm -rf "$WORK"' EXIT

# Lattice: side x side x layers sites, at least N.
read -r SIDE LAYERS < <(awk -v n="$N" 'BEGIN { s = int(exp(log(n) / 3) + 0.5);
  l = int((n + s * s - 1) / (s * s)); print s, l }')
ATOMS=$((SIDE * SIDE * LAYERS))

cat >"$WORK/write.lmp" <<LMP
units lj
atom_style sphere
boundary p p p
comm_modify vel yes
# reduced density 1/0.99^3: lattice spacing 0.99 < diameter 1, so neighbours overlap slightly
lattice sc $(awk 'BEGIN { printf "%.9f", 1 / (0.99 ^ 3) }')
region box block 0 $SIDE 0 $SIDE 0 $LAYERS
create_box 1 box
create_atoms 1 box
set type 1 diameter 1.0 density 1.0
velocity all create 0.01 4928459 loop geom
variable kn equal 3.8e5*PI/6
variable kt equal 2.0/7.0*v_kn
pair_style granular
pair_coeff * * hooke \${kn} 0.87556105264221173 tangential linear_history \${kt} 0.0 0.5 damping tsuji
neighbor 0.2 bin
fix nve all nve/sphere
timestep 5e-5
thermo 1
run 1
shell date +%s.%N
write_restart $WORK/chute.restart
shell date +%s.%N
shell sync $WORK/chute.restart
shell date +%s.%N
LMP

cat >"$WORK/read.lmp" <<LMP
shell date +%s.%N
read_restart $WORK/chute.restart
shell date +%s.%N
LMP

stamps() { grep -E '^[0-9]+\.[0-9]+$'; }
echo "LAMMPS: $ATOMS atoms ($SIDE x $SIDE x $LAYERS simple cubic), writing restart..." >&2
mapfile -t W < <(cd "$WORK" && "$LMP" -in write.lmp -log none -screen none | stamps)
mapfile -t R < <(cd "$WORK" && "$LMP" -in read.lmp -log none -screen none | stamps)
LMP_BYTES=$(stat -c %s "$WORK/chute.restart")
rm -f "$WORK/chute.restart"

echo "Chute: $N particles, writing checkpoint..." >&2
CHUTE=$("$BENCH" --dir "$WORK" --repeat 3 "$N" | grep '^RESULT')
field() { sed -E "s/.* $1=([^ ]+).*/\1/" <<<"$CHUTE"; }

awk -v atoms="$ATOMS" -v bytes="$LMP_BYTES" -v w0="${W[0]}" -v w1="${W[1]}" -v w2="${W[2]}" \
    -v r0="${R[0]}" -v r1="${R[1]}" -v n="$(field particles)" -v pairs="$(field pairs)" \
    -v cbytes="$(field disk_bytes)" -v cwrite="$(field write_s)" -v cread="$(field read_s)" '
BEGIN {
  printf "%-8s %10s %12s %12s %8s %14s %8s\n", "", "particles", "pairs/part.", "file MB", "B/part.", "write(+fsync) s", "read s"
  printf "%-8s %10d %12.2f %12.1f %8.1f %6.3f (%6.3f) %8.3f\n", "LAMMPS", atoms, 3.0,
         bytes / 1e6, bytes / atoms, w1 - w0, w2 - w0, r1 - r0
  printf "%-8s %10d %12.2f %12.1f %8.1f %6s (%6.3f) %8.3f\n", "Chute", n, pairs / n,
         cbytes / 1e6, cbytes / n, "", cwrite, cread
}'
