# libFuzzer targets (CHUTE_FUZZ=ON, clang): one per reader of untrusted bytes. Each is
# built with -fsanitize=fuzzer,address,undefined; .ci/fuzz.sh runs each for a bounded time
# from its seed corpus in corpus/<target>/.
set(CHUTE_FUZZ_TARGETS fuzz_manifest fuzz_canonical fuzz_overrides fuzz_checkpoint
                       fuzz_event_log fuzz_bundle fuzz_import fuzz_lammps_data fuzz_profiles)
foreach(target ${CHUTE_FUZZ_TARGETS})
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE chute_provenance chute_experiments chute_storage
                        chute_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# fuzz_profiles checks its input against the genuine seed file's hash, as a run's log would.
file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_profiles/genuine.h5 CHUTE_GENUINE_SHA256)
target_compile_definitions(fuzz_profiles PRIVATE
                           CHUTE_FUZZ_GENUINE_PROFILES_SHA256="${CHUTE_GENUINE_SHA256}")
