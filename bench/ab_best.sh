#!/usr/bin/env bash
# A/B of engine builds by their best times: each repetition runs every binary once, in turn,
# on one prepared state, and each binary's fastest run (the one the host disturbed least)
# is kept, for the whole step and for its phases. On a VM whose speed swings by 2x within
# minutes the best of several alternating runs moves far less than any single run; this is
# how bench/results/round8.md compared its variants. (bench/ab_engines.sh gives the
# medians of the ratios within repetitions instead.)
#
# usage: bench/ab_best.sh STATE.data BIN...
#   REPS=6       repetitions
#   STEPS=500    timed steps per run
#   THREADS=1    threads per run (OMP_WAIT_POLICY=ACTIVE for more than one)
# A binary may be a wrapper script that adds options or variables, e.g.
# `CHUTE_SIMD=avx2 exec bench_engine "$@"`. Every run's digest must equal the first run's:
# the variants compared are meant to be exact, and the script stops if one is not.
set -euo pipefail

[ $# -ge 2 ] || { sed -n '2,15p' "$0" >&2; exit 2; }
state=$1
shift
reps=${REPS:-6}
steps=${STEPS:-500}
threads=${THREADS:-1}

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" | head -1; }
lowest() { awk -v a="$1" -v b="$2" 'BEGIN { print (a == "" || b + 0 < a + 0) ? b : a }'; }

declare -A best_s best_pairs best_gather best_integrate
digest0=""
for ((r = 0; r < reps; ++r)); do
  for bin in "$@"; do
    out=$(OMP_WAIT_POLICY=ACTIVE "$bin" --data "$state" --steps "$steps" --threads "$threads" \
      --phases)
    result=$(echo "$out" | grep '^RESULT')
    phases=$(echo "$out" | grep '^PHASES')
    d=$(echo "$result" | field digest)
    [ -z "$digest0" ] && digest0=$d
    if [ "$d" != "$digest0" ]; then
      echo "$bin ended with digest $d, an earlier run with $digest0" >&2
      exit 1
    fi
    best_s[$bin]=$(lowest "${best_s[$bin]:-}" "$(echo "$result" | field seconds)")
    best_pairs[$bin]=$(lowest "${best_pairs[$bin]:-}" "$(echo "$phases" | field pairs)")
    best_gather[$bin]=$(lowest "${best_gather[$bin]:-}" "$(echo "$phases" | field gather)")
    best_integrate[$bin]=$(lowest "${best_integrate[$bin]:-}" "$(echo "$phases" | field integrate)")
  done
done
echo "best of $reps alternating runs, $steps steps, $threads thread(s), digest $digest0:"
first=$1
for bin in "$@"; do
  ratio=$(awk -v a="${best_s[$first]}" -v b="${best_s[$bin]}" 'BEGIN { printf "%.3f", a / b }')
  echo "$bin: ${best_s[$bin]} s (speed vs $first: $ratio); pairs ${best_pairs[$bin]} s," \
    "gather ${best_gather[$bin]} s, integrate ${best_integrate[$bin]} s"
done
