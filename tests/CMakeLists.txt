# One Catch2 test file per unit (test_<unit>.cpp), all in one binary so adding a file needs
# no CMake edit. Slow physics tests are tagged [slow] and run as their own CTest entry.
include(Catch)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(chute_tests main.cpp ${TEST_SOURCES})
target_link_libraries(chute_tests PRIVATE chute_experiments chute_storage chute_provenance
                      chute_core Catch2::Catch2)
target_compile_definitions(chute_tests PRIVATE
  CHUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CHUTE_BINARY="$<TARGET_FILE:chute>")
# The [e2e] tests run the chute binary: build it whenever the tests are built.
add_dependencies(chute_tests chute)
# A full disk on demand for the full-disk sweep (support/enospc_preload.c), LD_PRELOADed
# into the binary by the tests; linked into nothing.
add_library(chute_enospc_preload SHARED support/enospc_preload.c)
target_link_libraries(chute_enospc_preload PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(chute_tests chute_enospc_preload)
target_compile_definitions(chute_tests PRIVATE
  CHUTE_ENOSPC_PRELOAD="$<TARGET_FILE:chute_enospc_preload>")
# [fuzz-seeds] is a tool (it writes the import fuzzer's seeds when asked), not a test.
# --warn NoTests: an entry whose name matches no case fails instead of passing with "No tests
# ran". CTest splits a case's name at ';' (a CMake list) and Catch reads ',' and brackets as
# its own syntax, so such a name used to become entries that ran nothing and passed.
catch_discover_tests(chute_tests TEST_SPEC "~[slow]~[slurm]~[fuzz-seeds]" TEST_PREFIX "unit: "
                     EXTRA_ARGS --warn NoTests)
add_test(NAME "slow: physics of a flowing chute" COMMAND chute_tests "[slow]")
# The [slurm] tests share one test cluster (tests/slurm/cluster.sh) in one process, and
# time limits are wall-clock: alone, so no other test takes their cores.
add_test(NAME "slurm: sweeps and long runs on a one-node cluster" COMMAND chute_tests "[slurm]")
set_tests_properties("slurm: sweeps and long runs on a one-node cluster" PROPERTIES RUN_SERIAL TRUE)

# MPI: the engine over 1-4, 6, 9 and 16 ranks (oversubscribed on small machines) gives the single
# process's digests (tests/mpi/). Binaries with their own main, run under mpiexec.
if(CHUTE_WITH_MPI)
  # A test binary's "[mpi]" cases alone ("NAME on 1 rank") and under mpiexec on each of RANKS
  # ("NAME on P ranks"). --oversubscribe: more ranks than cores; mpi_yield_when_idle: waiting
  # ranks give their core away instead of spinning (the machine is shared).
  function(chute_mpi_test name target timeout)
    add_test(NAME "${name} on 1 rank" COMMAND ${target} "[mpi]")
    foreach(ranks ${ARGN})
      add_test(NAME "${name} on ${ranks} ranks"
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                       --mca mpi_yield_when_idle 1 ${MPIEXEC_PREFLAGS}
                       $<TARGET_FILE:${target}> ${MPIEXEC_POSTFLAGS} "[mpi]")
      set_tests_properties("${name} on ${ranks} ranks" PROPERTIES
        ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT ${timeout})
    endforeach()
  endfunction()
  # rank 0 runs the tests, the other ranks follow its engines (tests/mpi/main.cpp)
  add_executable(chute_mpi_tests mpi/main.cpp mpi/test_rank_digest.cpp mpi/test_rank_sums.cpp)
  # the rank part's collectives, every rank running the test body (tests/mpi/spmd_main.cpp)
  add_executable(chute_mpi_spmd_tests mpi/spmd_main.cpp mpi/test_rank_part.cpp
                                      mpi/test_spmd_report.cpp)
  foreach(target chute_mpi_tests chute_mpi_spmd_tests)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE chute_experiments chute_core Catch2::Catch2)
  endforeach()
  chute_mpi_test("mpi: digests" chute_mpi_tests 300 2 3 4 6 9 16)
  chute_mpi_test("mpi: the rank part" chute_mpi_spmd_tests 120 2 4 9 16)
  # a rank beyond 0 that fails prints its report (the job's output names rank 1's failure)
  add_test(NAME "mpi: a failure on rank 1 alone comes with its report"
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   --mca mpi_yield_when_idle 1 ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:chute_mpi_spmd_tests> ${MPIEXEC_POSTFLAGS} "[spmd-report]")
  set_tests_properties("mpi: a failure on rank 1 alone comes with its report" PROPERTIES
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT 60
    PASS_REGULAR_EXPRESSION "rank 1 failed; its report:.*rank == expected.*end of rank 1's report")
endif()
if(CHUTE_WITH_MPI)
  # the CLI under mpirun: same digest, checkpoint objects and profiles as one process, the
  # ranks in `chute log`, and a run moved between rank counts by resume
  add_test(NAME "mpi: chute run and resume over 1, 3 and 4 ranks"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_ranks.sh $<TARGET_FILE:chute>
                   ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow.toml ${MPIEXEC_EXECUTABLE} 3)
  set_tests_properties("mpi: chute run and resume over 1, 3 and 4 ranks" PROPERTIES TIMEOUT 300)
  # the same with the samples summed exactly over the ranks (output.summation = "exact")
  add_test(NAME "mpi: exact sums: chute run and resume over 1, 3 and 4 ranks"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_ranks.sh $<TARGET_FILE:chute>
                   ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow_exact.toml
                   ${MPIEXEC_EXECUTABLE} 3)
  set_tests_properties("mpi: exact sums: chute run and resume over 1, 3 and 4 ranks"
                       PROPERTIES TIMEOUT 300)
  # the same on 6 ranks (3 x 2), and on 9 (3 x 3) and 16 (4 x 4) with a base wide enough
  # for their grids: every rank then has 8 neighbours
  add_test(NAME "mpi: chute run and resume over 1, 4 and 6 ranks"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_ranks.sh $<TARGET_FILE:chute>
                   ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow.toml ${MPIEXEC_EXECUTABLE} 6)
  foreach(ranks 9 16)
    add_test(NAME "mpi: chute run and resume over 1, 4 and ${ranks} ranks, a wider base"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_ranks.sh $<TARGET_FILE:chute>
                     ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow_wide.toml
                     ${MPIEXEC_EXECUTABLE} ${ranks})
  endforeach()
  set_tests_properties("mpi: chute run and resume over 1, 4 and 6 ranks"
                       "mpi: chute run and resume over 1, 4 and 9 ranks, a wider base"
                       "mpi: chute run and resume over 1, 4 and 16 ranks, a wider base"
                       PROPERTIES TIMEOUT 300)
  # a rank that throws (in a step, preparing a call) or is killed: failed in the log or the
  # job ended, the store intact, and resume on another rank count gives the same digest
  add_test(NAME "mpi: a failing or killed rank, then resume"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_rank_failure.sh $<TARGET_FILE:chute>
                   ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow.toml ${MPIEXEC_EXECUTABLE})
  set_tests_properties("mpi: a failing or killed rank, then resume" PROPERTIES TIMEOUT 300)
  # fork, replay (with snapshots) and reproduce (a run, a bundle) on 3 ranks
  add_test(NAME "mpi: chute fork, replay and reproduce on 3 ranks"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_verbs.sh $<TARGET_FILE:chute>
                   ${CMAKE_CURRENT_SOURCE_DIR}/manifests/e2e_flow.toml ${MPIEXEC_EXECUTABLE} 3)
  set_tests_properties("mpi: chute fork, replay and reproduce on 3 ranks" PROPERTIES TIMEOUT 300)
endif()
# Layer probes: each is compiled with only the include roots of the library it stands
# for, and never built with the rest (EXCLUDE_FROM_ALL). check_layers.cmake builds them one
# by one: an upward include must fail as a missing header, the control must compile.
set(_chute_probes)
foreach(probe
    "experiments_includes_provenance:chute_experiments:fail:provenance/manifest/manifest.hpp"
    "experiments_includes_storage:chute_experiments:fail:storage/checkpoint.hpp"
    "storage_includes_provenance:chute_storage:fail:provenance/manifest/keys.hpp"
    "core_includes_experiments:chute_core:fail:experiments/chute_setup.hpp"
    "storage_includes_below:chute_storage:pass:-"
    "provenance_manifest_includes_run:chute_provenance_manifest:fail:provenance/run/run_driver.hpp"
    "provenance_run_includes_batch:chute_provenance_run:fail:provenance/batch/sweep.hpp"
    "provenance_batch_includes_below:chute_provenance_batch:pass:-")
  string(REPLACE ":" ";" parts ${probe})
  list(GET parts 0 name)
  list(GET parts 1 library)
  list(GET parts 2 expect)
  list(GET parts 3 header)
  add_library(layer_probe_${name} OBJECT EXCLUDE_FROM_ALL layers/${name}.cpp)
  target_link_libraries(layer_probe_${name} PRIVATE ${library})
  list(APPEND _chute_probes "layer_probe_${name}:${expect}:${header}")
endforeach()
string(REPLACE ";" "|" _chute_probe_list "${_chute_probes}")
add_test(NAME "layers: an upward include fails to build"
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} "-DPROBES=${_chute_probe_list}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.cmake)
# It runs the build tool in the build tree: alone, so it races no other build step.
set_tests_properties("layers: an upward include fails to build" PROPERTIES RUN_SERIAL TRUE)
# The store's JSON and its HTML report (issue 31), driven from Python through the chute
# binary; the browser test runs Chromium headless and keeps its screenshots in
# test-artifacts/ (77: skipped where chromium is missing, a failure under CI=true, as in
# .ci/test).
add_test(NAME "report: --json of every listing verb against its text"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_json_output.py
                 $<TARGET_FILE:chute>)
add_test(NAME "report: chute report's pages, links and scripts in headless Chromium"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report_browser.py
                 $<TARGET_FILE:chute> ${PROJECT_BINARY_DIR}/test-artifacts)
add_test(NAME "report: the README's worked Python example runs"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_readme_example.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties("report: --json of every listing verb against its text"
                     "report: chute report's pages, links and scripts in headless Chromium"
                     PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
