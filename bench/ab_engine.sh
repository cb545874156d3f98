#!/usr/bin/env bash
# Two builds of the engine timed in alternation on the same data files (a refactor's speed
# check): each repetition runs A then B, 1 thread pinned to CPU 0 (and THREADS=2 for two
# threads, unpinned), and the digests must agree. Prints a markdown table of the best and
# median rates (particle-steps per second) of each, and B / A of the bests.
#
#   bench/ab_engine.sh A_BENCH_ENGINE B_BENCH_ENGINE DATA...   (STEPS=1000 REPS=5 THREADS=1)
set -euo pipefail
a=$1 b=$2
shift 2
steps=${STEPS:-1000} reps=${REPS:-5} threads=${THREADS:-1}
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p"; }
run() {  # binary data -> "rate digest"
  local pin=()
  [ "$threads" = 1 ] && pin=(taskset -c 0)
  local line
  line=$(OMP_WAIT_POLICY=PASSIVE "${pin[@]}" "$1" --data "$2" --steps "$steps" --threads "$threads" | grep '^RESULT')
  echo "$(field rate <<< "$line") $(field digest <<< "$line")"
}
stats() { sort -g | awk '{v[NR]=$1} END {printf "%.2f M best, %.2f M median", v[NR]/1e6, (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)/1e6}'; }
echo "| data | particles | A | B | B / A (bests) |"
echo "|---|---|---|---|---|"
for data in "$@"; do
  ra=() rb=()
  for ((r = 1; r <= reps; ++r)); do
    read -r x da <<< "$(run "$a" "$data")"
    read -r y db <<< "$(run "$b" "$data")"
    [ "$da" = "$db" ] || { echo "digests differ on $data: $da $db" >&2; exit 1; }
    ra+=("$x") rb+=("$y")
  done
  best_a=$(printf '%s\n' "${ra[@]}" | sort -g | tail -1) best_b=$(printf '%s\n' "${rb[@]}" | sort -g | tail -1)
  printf '| %s | %s | %s | %s | %.3f |\n' "$(basename "$(dirname "$data")")" \
    "$(awk '/ atoms$/ {print $1; exit}' "$data")" "$(printf '%s\n' "${ra[@]}" | stats)" \
    "$(printf '%s\n' "${rb[@]}" | stats)" "$(awk -v x="$best_b" -v y="$best_a" 'BEGIN {print x / y}')"
done
