#!/usr/bin/env bash
# Engine throughput, Chute against LAMMPS, on flowing chutes of alpha = 1, 2, 4, 8.
#
# For each alpha (f_c = 0.5; alpha = 1 is monodisperse, f_c = 0, no coarse base) Chute
# builds a 40 x 40 pile of resting height 22 (one tile settled with softer, more dissipative
# contacts to save time, then copied 4x4, or 2x2 for alpha 8 whose box must span two
# interaction ranges), tilts it to 22 degrees and lets it flow 2000 steps with the paper's
# contacts; the state is written as state.data + in.chute. Then the same STEPS steps from that
# file are timed in Chute (1 and 2 OpenMP threads) and in LAMMPS (1 rank, and 2 MPI ranks
# when mpirun exists). Results go to bench/results/engine_vs_lammps.md.
#
# usage: bench/engine_vs_lammps.sh [BUILD_DIR]     (default: ./build; needs bench_engine)
#   STEPS=2000     timed steps per run
#   WORK=DIR       keep the prepared states here (default: a temporary folder)
#   REUSE=1        reuse WORK/alpha*/state.data from an earlier run (skips preparation)
#   ALPHAS="1 2"   a subset of the cases
#   SIZE="40 40 22"  base length, width and resting height (a quick check: "24 24 8")
# Timings on a shared machine drift by tens of percent; the table records the CPU share
# each run got (Chute: process CPU time / wall time / threads; LAMMPS: its own "% CPU use").
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../build}" && pwd)
bench=$build/bench/bench_engine
steps=${STEPS:-2000}
alphas=${ALPHAS:-"1 2 4 8"}
read -r length width height <<< "${SIZE:-40 40 22}"
work=${WORK:-$(mktemp -d -t chute-engine-vs-lammps-XXXXXX)}
results=$here/results/engine_vs_lammps.md
mkdir -p "$here/results" "$work"

[ -x "$bench" ] || { echo "no $bench: build the bench_engine target first" >&2; exit 2; }
command -v lmp > /dev/null || { echo "lmp not on PATH (apt install lammps)" >&2; exit 2; }
have_mpi=0
if command -v mpirun > /dev/null; then have_mpi=1; fi

# alpha -> "f_c tile coverage"
case_args() {
  case "$1" in
    1) echo "0.0 4x4 0.0" ;;
    2) echo "0.5 4x4 0.28" ;;
    4) echo "0.5 4x4 0.28" ;;
    8) echo "0.5 2x2 0.28" ;;
    *) echo "unknown alpha $1" >&2; exit 2 ;;
  esac
}

# "RESULT threads=1 ... rate=5.1e+06 cpu=97% ..." -> the value of one field
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" | head -1; }

# Atom-steps/s and CPU share of a LAMMPS log: "Loop time of T on P procs for N steps with M atoms"
lammps_rate() {
  awk '/^Loop time of/ {t=$4; n=$9; m=$12} /CPU use with/ {c=$1}
       END {if (t > 0) printf "%.4g %s\n", m*n/t, c; else print "nan nan"}' "$1"
}

rows=()
contended=0
start_load=$(cut -d' ' -f1-3 /proc/loadavg)
t_start=$(date +%s)
for a in $alphas; do
  read -r fc tile coverage <<< "$(case_args "$a")"
  dir=$work/alpha$a
  mkdir -p "$dir"
  if [ -z "${REUSE:-}" ] || [ ! -f "$dir/state.data" ]; then
    echo "== alpha $a: preparing (settle one tile, tile $tile, tilt, flow 2000 steps)" >&2
    # one thread: on a shared machine a second OpenMP thread often waits more than it works
    OMP_NUM_THREADS=1 "$bench" --alpha "$a" --fc "$fc" --length "$length" --width "$width" \
      --height "$height" \
      --tile "$tile" --coverage "$coverage" --settle 12 --flow 2000 --steps "$steps" -o "$dir" \
      --prepare-only 2> "$dir/prepare.txt"
  fi
  echo "== alpha $a: Chute, 1 and 2 threads" >&2
  "$bench" --data "$dir/state.data" --steps "$steps" --threads 1,2 > "$dir/chute.txt"
  # Where another process holds a core, a spinning OpenMP barrier waits a whole time slice
  # for the descheduled thread; passive waiting yields instead.
  OMP_WAIT_POLICY=PASSIVE "$bench" --data "$dir/state.data" --steps "$steps" --threads 2 \
    > "$dir/chute_passive.txt"
  c1=$(grep "threads=1 " "$dir/chute.txt")
  c2=$(grep "threads=2 " "$dir/chute.txt")
  c2p=$(grep "threads=2 " "$dir/chute_passive.txt")
  n=$(echo "$c1" | field particles)
  echo "== alpha $a: LAMMPS, 1 rank" >&2
  (cd "$dir" && lmp -in in.chute -var steps "$steps" -log lammps1.log -screen none)
  read -r l1 l1cpu <<< "$(lammps_rate "$dir/lammps1.log")"
  l2=nan l2cpu=nan l2y=nan l2ycpu=nan
  if [ $have_mpi = 1 ]; then
    echo "== alpha $a: LAMMPS, 2 ranks" >&2
    (cd "$dir" && mpirun -np 2 --allow-run-as-root --oversubscribe \
      lmp -in in.chute -var steps "$steps" -log lammps2.log -screen none > /dev/null)
    read -r l2 l2cpu <<< "$(lammps_rate "$dir/lammps2.log")"
    # the MPI counterpart of passive waiting: ranks yield while they wait for messages
    (cd "$dir" && mpirun -np 2 --allow-run-as-root --oversubscribe --mca mpi_yield_when_idle 1 \
      lmp -in in.chute -var steps "$steps" -log lammps2y.log -screen none > /dev/null)
    read -r l2y l2ycpu <<< "$(lammps_rate "$dir/lammps2y.log")"
  fi
  r1=$(echo "$c1" | field rate) r2=$(echo "$c2" | field rate) r2p=$(echo "$c2p" | field rate)
  touching=$(echo "$c1" | field touching)
  for share in "$(echo "$c2" | field cpu)" "$(echo "$c2p" | field cpu)" "$l2cpu"; do
    if [ "$share" != nan ] && [ "${share%%[.%]*}" -lt 75 ]; then contended=1; fi
  done
  rows+=("$(awk -v a="$a" -v fc="$fc" -v n="$n" -v r1="$r1" -v r2="$r2" -v l1="$l1" -v l2="$l2" \
    -v tp="$touching" -v r2p="$r2p" -v c2p="$(echo "$c2p" | field cpu)" -v l2y="$l2y" \
    -v p2y="$l2ycpu" \
    -v c1="$(echo "$c1" | field cpu)" -v c2="$(echo "$c2" | field cpu)" -v p1="$l1cpu" -v p2="$l2cpu" \
    'function m(x) { return x == "nan" ? "n/a" : sprintf("%.2f M", x / 1e6) }
     function q(x, y) { return (x == "nan" || y == "nan") ? "n/a" : sprintf("%.2f", x / y) }
     function best(x, y) { return (y != "nan" && y + 0 > x + 0) ? y : x }
     BEGIN { printf "| %s | %s | %s | %s | %s (%s) | %s (%s) | %s (%s) | %s (%s) | %s (%s) | %s (%s) | %s | %s |\n",
             a, fc, n, tp, m(r1), c1, m(r2), c2, m(r2p), c2p, m(l1), p1, m(l2), p2, m(l2y), p2y,
             q(r1, l1), q(best(r2, r2p), best(l2, l2y)) }')")
  echo "${rows[-1]}" >&2
done
t_end=$(date +%s)

{
  echo "# Engine throughput: Chute vs LAMMPS"
  echo
  echo "Particle-steps per second (M = 10^6) over $steps steps of a flowing chute at 22 degrees,"
  echo "from the same data file in both codes (fresh contacts). Model: k_n 2e5, e 0.9, mu 0.5,"
  echo "k_t = 2/7 k_n, dt 5e-5; $length x $width base, resting height $height; LAMMPS \`neighbor 0.15 bin\`."
  echo "In brackets: the CPU share each run got (low values: the cores were shared)."
  echo "Touching pairs: contacts at the end of Chute's run (the neighbour lists hold ~4 per particle)."
  echo "\"passive wait\": OMP_WAIT_POLICY=PASSIVE; \"yield\": mpirun --mca mpi_yield_when_idle 1. Both"
  echo "matter only when another process holds a core: a spinning barrier then waits out a time slice."
  echo
  echo "| alpha | f_c | particles | touching pairs | Chute 1 thread | Chute 2 threads | Chute 2 threads, passive wait | LAMMPS 1 rank | LAMMPS 2 ranks | LAMMPS 2 ranks, yield | Chute/LAMMPS 1 | Chute/LAMMPS 2 (best of each) |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -1);"
  echo "load average $start_load at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end;"
  echo "LAMMPS $(lmp -h | sed -n 's/^Large-scale[^-]*- //p' | head -1), $(date -u +%Y-%m-%d);"
  echo "total $((t_end - t_start)) s."
  if [ "$contended" = 1 ]; then
    echo
    echo "Some 2-thread or 2-rank runs got less than 75% of two cores: another process held"
    echo "a core, so those columns show behaviour under contention, not parallel scaling."
  fi
} > "$results"
cat "$results"
echo "prepared states kept in $work" >&2
