file(GLOB PROVENANCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# Build info, part of every run id. Compiler and flags are fixed when CMake configures;
# the git commit and dirty flag are re-read by every build (chute_git_state).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _chute_build_type)
set(CHUTE_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_chute_build_type}} ${CHUTE_FP_FLAGS}")
string(REPLACE ";" " " CHUTE_BUILD_FLAGS "${CHUTE_BUILD_FLAGS}")
string(REGEX REPLACE "[ \t]+" " " CHUTE_BUILD_FLAGS "${CHUTE_BUILD_FLAGS}")
string(STRIP "${CHUTE_BUILD_FLAGS}" CHUTE_BUILD_FLAGS)
string(REPLACE "\\" "\\\\" CHUTE_BUILD_FLAGS_ESCAPED "${CHUTE_BUILD_FLAGS}")
string(REPLACE "\"" "\\\"" CHUTE_BUILD_FLAGS_ESCAPED "${CHUTE_BUILD_FLAGS_ESCAPED}")
configure_file(build_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_config.hpp @ONLY)

find_package(Git QUIET)
set(_chute_git_state ${CMAKE_CURRENT_BINARY_DIR}/git_state.hpp)
add_custom_target(chute_git_state
  COMMAND ${CMAKE_COMMAND} -DGIT=${GIT_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${_chute_git_state} -P ${CMAKE_CURRENT_SOURCE_DIR}/git_state.cmake
  BYPRODUCTS ${_chute_git_state}
  COMMENT "Recording the git commit and dirty state"
  VERBATIM)

add_library(chute_provenance STATIC ${PROVENANCE_SOURCES})
add_dependencies(chute_provenance chute_git_state)
set_source_files_properties(build_info.cpp PROPERTIES OBJECT_DEPENDS ${_chute_git_state})
target_include_directories(chute_provenance PRIVATE ${CMAKE_CURRENT_BINARY_DIR}
                           ${HDF5_INCLUDE_DIRS})

if(TARGET zstd::libzstd_shared)
  set(_chute_zstd zstd::libzstd_shared)
else()
  set(_chute_zstd zstd::libzstd_static)
endif()

chute_layer_headers(chute_provenance provenance)
target_link_libraries(chute_provenance
  PUBLIC chute_core chute_experiments chute_storage tomlplusplus::tomlplusplus
  PRIVATE CapnProto::capnp ${HDF5_C_LIBRARIES} ${_chute_zstd} OpenSSL::Crypto)
