#!/bin/bash
# A rank failing or killed under mpirun. Usage: cli_rank_failure.sh CHUTE MANIFEST MPIEXEC
#  - rank 1 of 3 throws in the middle of a step (CHUTE_TEST_RANK_FAILURE, core/test_fault.hpp):
#    the run is `failed` with the rank, step and reason in `chute log`, chute exits non-zero,
#    and `chute resume` on 2 ranks ends with the one-process digest and profiles.h5;
#  - rank 2 of 3 throws while preparing a call: the same, resumed on 1 rank;
#  - rank 1 of 3 is killed with SIGKILL mid-run: mpirun ends the job, every object in the
#    store is intact (no torn checkpoint), and a resume on 2 ranks ends with the same digest.
set -euo pipefail
chute=$1 manifest=$2 mpiexec=$3
t=$(mktemp -d)
job=
trap '[ -n "$job" ] && kill -9 "$job" 2> /dev/null; rm -rf "$t"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
unset CHUTE_TEST_RANK_FAILURE
mpi=("$mpiexec" --oversubscribe --mca mpi_yield_when_idle 1 -np)
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
digest_of() { grep '^digest ' | tail -1; }
command -v zstd > /dev/null || fail "the zstd command is needed to check the objects (apt install zstd)"
# Every object decompresses and hashes to its address: nothing torn, nothing altered.
objects_intact() {
  local f name
  # (a dead writer's temporaries are hidden .tmp-* files, which the glob skips)
  for f in "$1"/objects/*/*; do
    name=$(basename "$(dirname "$f")")$(basename "$f")
    [ "$(zstd -dc "$f" | sha256sum | cut -d' ' -f1)" = "$name" ] || fail "object $f is damaged"
  done
}

one=$("$chute" run "$manifest" --store "$t/one" | digest_of)
[ -n "$one" ] || fail "no digest from the one-process run"
id=$(basename "$t"/one/runs/*)

# 1. a follower throws at step 8200 (after the checkpoints at 6667, 7334 and 8000)
set +e
CHUTE_TEST_RANK_FAILURE=1:8200 "${mpi[@]}" 3 "$chute" run "$manifest" --store "$t/thrown" \
  > "$t/thrown.out" 2> "$t/thrown.err"
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "a failing rank left chute with exit code 0"
[ -d "$t/thrown/runs/$id" ] || fail "the test fault changed the run id"
last=$("$chute" log "${id:0:12}" --store "$t/thrown" | tail -1)
echo "$last" | grep -q 'failed  step 8200  reason "rank 1 of 3 failed at step 8200: test failure' ||
  fail "the log's last record is not the failure of rank 1 at step 8200: $last"
grep -q "rank 1 of 3 failed at step 8200" "$t/thrown.err" || fail "stderr does not name rank 1"
"$chute" ls --store "$t/thrown" | grep -q "failed" || fail "chute ls does not list the run as failed"
objects_intact "$t/thrown"
resumed=$("${mpi[@]}" 2 "$chute" resume "${id:0:12}" --store "$t/thrown" | digest_of)
[ "$resumed" = "$one" ] || fail "resumed on 2 ranks after the failure: $resumed, one process: $one"
cmp "$t/one/runs/$id/profiles.h5" "$t/thrown/runs/$id/profiles.h5" || fail "profiles.h5 differ"

# 2. a follower cannot prepare a call: no rank runs it, the run fails cleanly
set +e
CHUTE_TEST_RANK_FAILURE=2:8200:prepare "${mpi[@]}" 3 "$chute" run "$manifest" \
  --store "$t/prepared" > /dev/null 2> "$t/prepared.err"
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "a rank failing to prepare left chute with exit code 0"
"$chute" log "${id:0:12}" --store "$t/prepared" | tail -1 |
  grep -q 'failed  step 8000  reason "rank 2 of 3 failed: test failure.*preparing the call' ||
  fail "the log does not record rank 2's failure to prepare"
resumed=$("$chute" resume "${id:0:12}" --store "$t/prepared" | digest_of)
[ "$resumed" = "$one" ] || fail "resumed on 1 rank after the failure: $resumed, one process: $one"

# 3. SIGKILL to rank 1 mid-run: a longer run of the same pile, so that the kill lands
# while it flows (its one-process digest is the reference)
sed 's/^duration = .*/duration = 2.0/' "$manifest" > "$t/long.toml"
long=$("$chute" run "$t/long.toml" --store "$t/long-one" | digest_of)
lid=$(basename "$t"/long-one/runs/*)
"${mpi[@]}" 3 "$chute" run "$t/long.toml" --store "$t/killed" > /dev/null 2> "$t/killed.err" &
job=$!
# rank 1 is the child of mpirun whose environment says so
rank1=
for _ in $(seq 600); do
  if [ -z "$rank1" ]; then
    for p in $(pgrep -P "$job" || true); do
      tr '\0' '\n' < "/proc/$p/environ" 2> /dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && rank1=$p
    done
  fi
  # kill once the run flows and has checkpointed past its settling
  if [ -n "$rank1" ] && [ -d "$t/killed/runs/$lid" ] &&
    [ "$("$chute" log "${lid:0:12}" --store "$t/killed" 2> /dev/null | grep -c checkpointed)" -ge 2 ]; then
    break
  fi
  kill -0 "$job" 2> /dev/null || break
  sleep 0.05
done
[ -n "$rank1" ] || fail "rank 1's process was not found"
kill -9 "$rank1" || fail "rank 1 had already exited: the run ended before the kill"
set +e
wait "$job"
rc=$?
set -e
job=
[ "$rc" -ne 0 ] || fail "mpirun exited 0 after a rank was killed"
grep -q finished <<< "$("$chute" log "${lid:0:12}" --store "$t/killed")" && fail "the killed run finished"
"$chute" ls --store "$t/killed" > /dev/null || fail "chute ls reports the store damaged after the kill"
objects_intact "$t/killed"
resumed=$("${mpi[@]}" 2 "$chute" resume "${lid:0:12}" --store "$t/killed" | digest_of)
[ "$resumed" = "$long" ] || fail "resumed on 2 ranks after the kill: $resumed, one process: $long"
cmp "$t/long-one/runs/$lid/profiles.h5" "$t/killed/runs/$lid/profiles.h5" ||
  fail "profiles.h5 differ after the kill and resume"
echo "ok: a thrown, a refused and a killed rank; every resume gives the one-process digest"
