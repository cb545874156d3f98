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
catch_discover_tests(chute_tests TEST_SPEC "~[slow]~[slurm]" TEST_PREFIX "unit: ")
add_test(NAME "slow: physics of a flowing chute" COMMAND chute_tests "[slow]")
# The [slurm] tests share one test cluster (tests/slurm/cluster.sh) in one process, and
# time limits are wall-clock: alone, so no other test takes their cores.
add_test(NAME "slurm: sweeps and long runs on a one-node cluster" COMMAND chute_tests "[slurm]")
set_tests_properties("slurm: sweeps and long runs on a one-node cluster" PROPERTIES RUN_SERIAL TRUE)
