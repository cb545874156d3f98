# provenance/ in three layers (README "Architecture"), each a library whose include
# direction the build enforces like the top-level layers: batch -> run -> manifest.
#   manifest/  the manifest: keys, presets, validation, canonical form, build info, adapters
#   run/       one run: driver, recorders, start sources, fork, replay, reproduce, bundles
#   batch/     many runs: sweeps, campaigns, ensembles, Slurm, child processes
file(GLOB PROVENANCE_MANIFEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/manifest/*.cpp)
file(GLOB PROVENANCE_RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp)
file(GLOB PROVENANCE_BATCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/batch/*.cpp)

# Build info, part of every run id. Compiler and flags are fixed when CMake configures;
# the git commit and dirty flag are re-read by every build (chute_git_state).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _chute_build_type)
set(CHUTE_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_chute_build_type}} ${CHUTE_FP_FLAGS}")
string(REPLACE ";" " " CHUTE_BUILD_FLAGS "${CHUTE_BUILD_FLAGS}")
string(REGEX REPLACE "[ \t]+" " " CHUTE_BUILD_FLAGS "${CHUTE_BUILD_FLAGS}")
string(STRIP "${CHUTE_BUILD_FLAGS}" CHUTE_BUILD_FLAGS)
string(REPLACE "\\" "\\\\" CHUTE_BUILD_FLAGS_ESCAPED "${CHUTE_BUILD_FLAGS}")
string(REPLACE "\"" "\\\"" CHUTE_BUILD_FLAGS_ESCAPED "${CHUTE_BUILD_FLAGS_ESCAPED}")
configure_file(manifest/build_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_config.hpp @ONLY)

find_package(Git QUIET)
set(_chute_git_state ${CMAKE_CURRENT_BINARY_DIR}/git_state.hpp)
add_custom_target(chute_git_state
  COMMAND ${CMAKE_COMMAND} -DGIT=${GIT_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${_chute_git_state} -P ${CMAKE_CURRENT_SOURCE_DIR}/manifest/git_state.cmake
  BYPRODUCTS ${_chute_git_state}
  COMMENT "Recording the git commit and dirty state"
  VERBATIM)

if(TARGET zstd::libzstd_shared)
  set(_chute_zstd zstd::libzstd_shared)
else()
  set(_chute_zstd zstd::libzstd_static)
endif()

add_library(chute_provenance_manifest STATIC ${PROVENANCE_MANIFEST_SOURCES})
add_dependencies(chute_provenance_manifest chute_git_state)
set_source_files_properties(manifest/build_info.cpp PROPERTIES OBJECT_DEPENDS ${_chute_git_state})
# build_info.cpp names the versions of Cap'n Proto, HDF5 and zstd a run was made with.
target_include_directories(chute_provenance_manifest PRIVATE ${CMAKE_CURRENT_BINARY_DIR}
                           ${HDF5_INCLUDE_DIRS})
chute_layer_headers(chute_provenance_manifest provenance/manifest)
target_link_libraries(chute_provenance_manifest
  PUBLIC chute_core chute_experiments chute_storage tomlplusplus::tomlplusplus
  PRIVATE CapnProto::capnp ${HDF5_C_LIBRARIES} ${_chute_zstd} OpenSSL::Crypto)

add_library(chute_provenance_run STATIC ${PROVENANCE_RUN_SOURCES})
target_include_directories(chute_provenance_run PRIVATE ${HDF5_INCLUDE_DIRS})
chute_layer_headers(chute_provenance_run provenance/run)
target_link_libraries(chute_provenance_run
  PUBLIC chute_provenance_manifest
  PRIVATE CapnProto::capnp ${HDF5_C_LIBRARIES} ${_chute_zstd} OpenSSL::Crypto)

add_library(chute_provenance_batch STATIC ${PROVENANCE_BATCH_SOURCES})
chute_layer_headers(chute_provenance_batch provenance/batch)
target_link_libraries(chute_provenance_batch PUBLIC chute_provenance_run)

# What the layers above (cli, tests, bench) link: all three.
add_library(chute_provenance INTERFACE)
target_link_libraries(chute_provenance INTERFACE chute_provenance_batch)
