#!/usr/bin/env bash
# ASan + UBSan build (clang 14) of the unit tests, run on the fast unit tags: any sanitizer
# report fails CI (UBSan does not recover; ASan's leak check is on). Shares its build folder
# with .ci/fuzz.sh, which adds the fuzz targets to the same instrumented libraries. Built
# without MPI: the unit tests run as one process (the MPI tests are the normal build's), and
# CI thereby also builds the CHUTE_WITH_MPI=OFF configuration.
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=PASSIVE
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
start=$(date +%s)
cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCHUTE_FUZZ=ON -DCHUTE_WITH_MPI=OFF ${CHUTE_CI_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CHUTE_CI_LAUNCHER}
cmake --build build-san -j"$(nproc)" --target chute_tests chute
built=$(date +%s)
# Everything but the slow physics test and the end-to-end runs of the (instrumented) binary;
# the hardening tests of the binary run too, as they exercise the readers of damaged files.
# The Slurm cluster test runs in the normal build's CTest entry only: it drives the binary
# through real daemons for minutes and reads no untrusted bytes the unit tests do not.
./build-san/tests/chute_tests "~[slow]~[e2e]~[slurm]~[fuzz-seeds],[hardening]"
end=$(date +%s)
echo "sanitize: build $((built - start)) s, tests $((end - built)) s"
