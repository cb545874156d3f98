#!/usr/bin/env bash
# Two MPI ranks x one thread against one rank x two threads, on the same run: the flowing
# rate (particle-steps/s, from chute's progress line) of `chute run MANIFEST --steps STEPS`
# each way, REPS times interleaved, plus the check that both end with the same digest.
# Needs a quiet machine with at least two cores for figures worth reporting.
#
# usage: bench/ranks_vs_threads.sh MANIFEST [BUILD_DIR]   (default ./build)
#   STEPS=2000  flowing steps per run;  REPS=3  repetitions
set -euo pipefail
manifest=$1
build=${2:-build}
chute=$build/cli/chute
steps=${STEPS:-2000}
reps=${REPS:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
rate() { tr '\r' '\n' | grep '^flowing' | tail -1 | sed -E 's/.* ([0-9.]+) M particle-steps\/s.*/\1/'; }
for rep in $(seq "$reps"); do
  rm -rf "$t/a" "$t/b"
  threads=$("$chute" run "$manifest" --store "$t/a" --steps "$steps" --threads 2 2>&1 | tee "$t/a.log" | rate)
  ranks=$(mpiexec -np 2 --bind-to core "$chute" run "$manifest" --store "$t/b" --steps "$steps" \
            --threads 1 2>&1 | tee "$t/b.log" | rate)
  da=$(grep '^digest' "$t/a.log" | tail -1) db=$(grep '^digest' "$t/b.log" | tail -1)
  [ "$da" = "$db" ] || { echo "digests differ: $da / $db" >&2; exit 1; }
  echo "rep $rep: 1 rank x 2 threads $threads M/s, 2 ranks x 1 thread $ranks M/s ($da)"
done
