#!/usr/bin/env bash
# libFuzzer (clang 14, -fsanitize=fuzzer,address,undefined) on every reader of untrusted
# bytes, each for FUZZ_SECONDS (default 40: CI stays under 45 minutes with the MPI and
# campaign tests) from its seed corpus in tests/fuzz/corpus/.
# Any crash, leak, timeout or sanitizer report fails CI; the input that caused it is left
# in build-san/fuzz-artifacts/ (add it to the target's corpus as a regression input once
# fixed). New inputs found go to a scratch corpus, so the repository's seeds never change.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-40}
targets="fuzz_manifest fuzz_canonical fuzz_overrides fuzz_checkpoint fuzz_event_log fuzz_bundle
         fuzz_import fuzz_lammps_data fuzz_profiles"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCHUTE_FUZZ=ON -DCHUTE_WITH_MPI=OFF ${CHUTE_CI_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CHUTE_CI_LAUNCHER}
# shellcheck disable=SC2086
cmake --build build-san -j"$(nproc)" --target $targets
mkdir -p build-san/fuzz-artifacts
total=0
for t in $targets; do
  work=$(mktemp -d)
  log=build-san/fuzz-artifacts/$t.log
  if ! "./build-san/tests/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="build-san/fuzz-artifacts/$t-" \
      "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz: $t FAILED (log $log)"
    rm -rf "$work"
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  echo "fuzz: $t ${runs:-?} executions in ${seconds} s, no findings"
  total=$((total + ${runs:-0}))
  rm -rf "$work"
done
echo "fuzz: $total executions in total"
