#!/bin/bash
# `chute run` under mpirun: the e2e_flow run on 1 rank, on P ranks x 2 threads, and
# started on 4 ranks then resumed on 1 and on 3, must all end with the same digest, the same
# checkpoint objects (addresses) and a byte-identical profiles.h5; `chute log` names the
# ranks and threads of each segment. Usage: cli_ranks.sh CHUTE MANIFEST MPIEXEC RANKS
set -euo pipefail
chute=$1 manifest=$2 mpiexec=$3 ranks=$4
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
on() {
  local n=$1
  shift
  "$mpiexec" -np "$n" --oversubscribe --mca mpi_yield_when_idle 1 "$chute" "$@"
}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
objects() { (cd "$1/objects" && find . -type f | sort); }
digest_of() { grep '^digest ' | tail -1; }

one=$("$chute" run "$manifest" --store "$t/one" | digest_of)
[ -n "$one" ] || fail "no digest from the one-process run"
many=$(on "$ranks" run "$manifest" --store "$t/many" --threads 2 | digest_of)
[ "$many" = "$one" ] || fail "$ranks ranks x 2 threads: $many, one process: $one"
[ "$(objects "$t/many")" = "$(objects "$t/one")" ] || fail "checkpoint objects differ"
cmp "$t"/one/runs/*/profiles.h5 "$t"/many/runs/*/profiles.h5 || fail "profiles.h5 differ"
id=$(basename "$t"/one/runs/*)
grep -q "advanced .* ranks $ranks threads 2" <<< "$("$chute" log "${id:0:12}" --store "$t/many")" ||
  fail "chute log does not show 'ranks $ranks threads 2'"

# started on 4 ranks, stopped, resumed on 1, stopped again, finished on $ranks
on 4 run "$manifest" --store "$t/moved" --steps 1400 > /dev/null
"$chute" resume "${id:0:12}" --store "$t/moved" --until 0.4 > /dev/null
moved=$(on "$ranks" resume "${id:0:12}" --store "$t/moved" | digest_of)
[ "$moved" = "$one" ] || fail "4 -> 1 -> $ranks ranks: $moved, one process: $one"
# the stops add checkpoints off the schedule; every scheduled one is the same object
[ -z "$(comm -23 <(objects "$t/one") <(objects "$t/moved"))" ] ||
  fail "a checkpoint object of the one-process run is missing after the resumes"
grep -q "ranks 4 threads" <<< "$("$chute" log "${id:0:12}" --store "$t/moved")" || fail "no 4-rank segment"
grep -q "ranks 1 threads" <<< "$("$chute" log "${id:0:12}" --store "$t/moved")" || fail "no 1-rank segment"
echo "ok: $ranks ranks and 4 -> 1 -> $ranks ranks give $one"
