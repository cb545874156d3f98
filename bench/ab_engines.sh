#!/usr/bin/env bash
# A/B of engine builds on one prepared state: each repetition runs every binary once, one
# after another on one CPU, the starting binary rotating from one repetition to the next;
# the ratio to the first binary is taken within each repetition, and the median and range
# over repetitions are printed. This is how bench/results/round4.md compared variants on a
# VM whose speed drifts by tens of percent from minute to minute: neighbours in time see
# the same machine.
#
# usage: bench/ab_engines.sh STATE.data BASE_BIN OTHER_BIN...
#   REPS=11      repetitions
#   STEPS=300    timed steps per run
#   CPU=0        the CPU every run is pinned to (taskset)
# A binary may be a wrapper script that adds options, e.g. `exec bench_engine "$@"
# --pair-kernel batched`. Every run's digest must equal the first binary's: the variants
# compared are meant to be exact, and the script stops if one is not.
set -euo pipefail

[ $# -ge 3 ] || { sed -n '2,16p' "$0" >&2; exit 2; }
state=$1
shift
bins=("$@")
reps=${REPS:-11}
steps=${STEPS:-300}
cpu=${CPU:-0}

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" | head -1; }

declare -A rate
for ((r = 0; r < reps; ++r)); do
  line="rep $((r + 1)):"
  digest0=""
  for ((o = 0; o < ${#bins[@]}; ++o)); do
    b=$(((o + r) % ${#bins[@]}))
    out=$(OMP_NUM_THREADS=1 taskset -c "$cpu" "${bins[$b]}" --data "$state" --steps "$steps" \
      --threads 1)
    rate[$r,$b]=$(echo "$out" | field rate)
    d=$(echo "$out" | field digest)
    [ -z "$digest0" ] && digest0=$d
    if [ "$d" != "$digest0" ]; then
      echo "${bins[$b]} ended with digest $d, another binary with $digest0" >&2
      exit 1
    fi
  done
  for ((b = 0; b < ${#bins[@]}; ++b)); do
    line="$line $(awk -v x="${rate[$r,$b]}" -v y="${rate[$r,0]}" 'BEGIN { printf "%.3g (%.3f)", x, x / y }')"
  done
  echo "$line"
done
for ((b = 1; b < ${#bins[@]}; ++b)); do
  for ((r = 0; r < reps; ++r)); do
    awk -v x="${rate[$r,$b]}" -v y="${rate[$r,0]}" 'BEGIN { printf "%.4f\n", x / y }'
  done | sort -g | awk -v name="${bins[$b]}" '{ v[NR] = $1 }
    END { printf "%s / %s: median %.3f, range %.3f-%.3f over %d repetitions\n", name, "base",
          (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2), v[1], v[NR], NR }'
done
