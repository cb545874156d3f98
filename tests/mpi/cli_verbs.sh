#!/bin/bash
# fork, replay and reproduce under mpirun: on RANKS ranks each gives what one process gives.
#  - fork RUN@STEP --set run.angle_deg=24: the same fork run id, final digest, checkpoint
#    objects and profiles.h5 bytes;
#  - replay --from/--to --snapshots: the same verified digests, slice file and snapshots;
#  - reproduce RUN and reproduce BUNDLE: every recorded digest identical (exit 0).
# Usage: cli_verbs.sh CHUTE MANIFEST MPIEXEC RANKS
set -euo pipefail
chute=$1 manifest=$2 mpiexec=$3 ranks=$4
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
unset CHUTE_TEST_RANK_FAILURE
on() {
  local n=$1
  shift
  "$mpiexec" -np "$n" --oversubscribe --mca mpi_yield_when_idle 1 "$chute" "$@"
}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
digest_of() { grep '^digest ' | tail -1; }
objects() { (cd "$1/objects" && find . -type f | sort); }
# every file under a folder with its SHA-256, by relative path
files() { (cd "$1" && find . -type f | sort | xargs sha256sum); }

"$chute" run "$manifest" --store "$t/base" > /dev/null 2>&1
id=$(basename "$t"/base/runs/*)
cp -r "$t/base" "$t/one"
cp -r "$t/base" "$t/many"

# fork from the checkpoint at step 8000 with a steeper chute
f1=$("$chute" fork "${id:0:12}@8000" --set run.angle_deg=24 --store "$t/one" 2> /dev/null | digest_of)
fm=$(on "$ranks" fork "${id:0:12}@8000" --set run.angle_deg=24 --store "$t/many" 2> /dev/null | digest_of)
[ -n "$f1" ] || fail "no digest from the one-process fork"
[ "$fm" = "$f1" ] || fail "fork on $ranks ranks: $fm, one process: $f1"
fork_id=$(cd "$t/one/runs" && ls | grep -v "^$id$")
[ -n "$fork_id" ] && [ -d "$t/many/runs/$fork_id" ] || fail "the fork's run id differs"
[ "$(objects "$t/many")" = "$(objects "$t/one")" ] || fail "fork checkpoint objects differ"
cmp "$t/one/runs/$fork_id/profiles.h5" "$t/many/runs/$fork_id/profiles.h5" ||
  fail "the fork's profiles.h5 differ"
grep -q "ranks $ranks threads" <<< "$("$chute" log "${fork_id:0:12}" --store "$t/many")" ||
  fail "chute log does not show the fork's $ranks-rank segment"

# replay a window with snapshots
r1=$("$chute" replay "${id:0:12}" --from 0.2 --to 0.3 --snapshots --store "$t/one" 2> /dev/null)
rm=$(on "$ranks" replay "${id:0:12}" --from 0.2 --to 0.3 --snapshots --store "$t/many" 2> /dev/null)
echo "$rm" | grep -q "digest verified" || fail "replay on $ranks ranks verified no digest: $rm"
[ "$(echo "$rm" | sed "s|$t/many|S|g")" = "$(echo "$r1" | sed "s|$t/one|S|g")" ] ||
  fail "replay reports differ: $rm / $r1"
[ -n "$(files "$t/one/runs/$id/slices")" ] || fail "the one-process replay wrote no slice"
[ "$(files "$t/many/runs/$id/slices")" = "$(files "$t/one/runs/$id/slices")" ] ||
  fail "replay slices or snapshots differ between 1 and $ranks ranks"

# reproduce the run, and its bundle
on "$ranks" reproduce "${id:0:12}" --store "$t/base" > "$t/rep.out" 2> /dev/null ||
  fail "reproduce on $ranks ranks failed: $(cat "$t/rep.out")"
grep -q "identical at all" "$t/rep.out" || fail "reproduce did not compare the digests"
"$chute" export "${id:0:12}" -o "$t/run.chute" --store "$t/base" > /dev/null
on "$ranks" reproduce "$t/run.chute" --store "$t/scratch" > "$t/bundle.out" 2> /dev/null ||
  fail "reproduce of the bundle on $ranks ranks failed: $(cat "$t/bundle.out")"
grep -q "identical at all" "$t/bundle.out" || fail "reproduce of the bundle compared nothing"
echo "ok: fork, replay and reproduce on $ranks ranks give the one-process digests and files"
