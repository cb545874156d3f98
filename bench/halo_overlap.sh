#!/usr/bin/env bash
# The ghost update overlapped with the interior pairs, against the same engine without it
# (CHUTE_HALO_OVERLAP=0): 2 ranks x 1 thread from the same data files, the two settings
# interleaved in each repetition, the digests compared (the bits must not move). Writes a
# markdown table of rates (particle-steps per second), their ratio and the time in
# communication per rank (bench_engine's COMM line), with medians.
#
#   bench/halo_overlap.sh BENCH_ENGINE OUT.md DATA...     (STEPS=1000 REPS=5 RANKS=2)
#
# Run on a quiet machine; the data files are bench_engine's (-o) or engine_vs_lammps.sh's.
set -euo pipefail
bench=$1 out=$2
shift 2
steps=${STEPS:-1000} reps=${REPS:-5} ranks=${RANKS:-2}
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}

field() { sed -n "s/.* $1=\([^ %]*\).*/\1/p"; }
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }

run() {  # overlap data -> "rate comm_seconds digest"
  local text
  text=$(CHUTE_HALO_OVERLAP=$1 mpirun -np "$ranks" --oversubscribe --mca mpi_yield_when_idle 1 \
    -x CHUTE_HALO_OVERLAP "$bench" --data "$2" --steps "$steps" --threads 1)
  echo "$(grep '^RESULT' <<< "$text" | field rate) $(grep '^COMM' <<< "$text" | field comm_seconds_per_rank) $(grep '^RESULT' <<< "$text" | field digest)"
}

{
  echo "# Ghost update overlapped with the interior pairs: $ranks ranks x 1 thread"
  echo
  echo "$steps steps per run, $reps interleaved repetitions; rate in particle-steps/s (M = 10^6);"
  echo "communication: seconds per rank inside the communicator over the run, waiting included."
  echo "Same binary, CHUTE_HALO_OVERLAP=0 (off) and 1 (on); the digests of every run are equal."
  echo
  echo "| data | particles | off: rate | on: rate | on / off (median, range) | off: communication | on: communication |"
  echo "|---|---|---|---|---|---|---|"
} > "$out"

for data in "$@"; do
  particles=$(awk '/ atoms$/ {print $1; exit}' "$data")
  off_rates=() on_rates=() ratios=() off_comm=() on_comm=() digest=""
  for ((r = 1; r <= reps; ++r)); do
    read -r off_rate off_c off_digest <<< "$(run 0 "$data")"
    read -r on_rate on_c on_digest <<< "$(run 1 "$data")"
    [ "$off_digest" = "$on_digest" ] || { echo "digests differ on $data: $off_digest $on_digest" >&2; exit 1; }
    [ -z "$digest" ] || [ "$digest" = "$on_digest" ] || { echo "digest moved between repetitions" >&2; exit 1; }
    digest=$on_digest
    off_rates+=("$off_rate") on_rates+=("$on_rate") off_comm+=("$off_c") on_comm+=("$on_c")
    ratios+=("$(awk -v a="$on_rate" -v b="$off_rate" 'BEGIN {printf "%.3f", a / b}')")
    echo "$(basename "$(dirname "$data")") rep $r: off $off_rate on $on_rate" >&2
  done
  m() { printf '%s\n' "$@" | median; }
  lo=$(printf '%s\n' "${ratios[@]}" | sort -g | head -1) hi=$(printf '%s\n' "${ratios[@]}" | sort -g | tail -1)
  printf '| %s | %s | %.2f M | %.2f M | %.3f (%s–%s) | %.3f s | %.3f s |\n' \
    "$(basename "$(dirname "$data")")" "$particles" \
    "$(awk -v x="$(m "${off_rates[@]}")" 'BEGIN {print x / 1e6}')" \
    "$(awk -v x="$(m "${on_rates[@]}")" 'BEGIN {print x / 1e6}')" \
    "$(m "${ratios[@]}")" "$lo" "$hi" "$(m "${off_comm[@]}")" "$(m "${on_comm[@]}")" >> "$out"
done
{
  echo
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //');"
  echo "load average $(cut -d' ' -f1-3 /proc/loadavg) at the end; $(date -u +%Y-%m-%d)."
} >> "$out"
cat "$out"
