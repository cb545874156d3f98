cmake_minimum_required(VERSION 3.22)
# C as well as C++: FindHDF5 and CapnProto's config both need a C compiler enabled.
project(chute VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Determinism: no fused multiply-add contraction, never -ffast-math. These flags are
# recorded in the build info and therefore in every run's code version.
set(CHUTE_FP_FLAGS -ffp-contract=off -fno-fast-math)
add_compile_options(${CHUTE_FP_FLAGS} -Wall -Wextra)

# Sanitizer and fuzzing builds (clang; off by default, so the normal build is unaffected).
# CHUTE_SANITIZE: every target with AddressSanitizer and UndefinedBehaviorSanitizer (.ci/
# sanitize.sh runs the unit tests so). CHUTE_FUZZ: that, plus libFuzzer coverage in the
# libraries and the targets of tests/fuzz (.ci/fuzz.sh).
option(CHUTE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(CHUTE_FUZZ "Build the libFuzzer targets in tests/fuzz (implies CHUTE_SANITIZE)" OFF)
if(CHUTE_SANITIZE OR CHUTE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CHUTE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(CapnProto REQUIRED)
find_package(zstd REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)
# Domain decomposition over MPI ranks (README "Running on a cluster"). Off: one rank only,
# and nothing else changes.
option(CHUTE_WITH_MPI "Build the MPI domain-decomposed engine" ON)
if(CHUTE_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

# Layers the build enforces (README "Architecture"): core <- experiments <- storage <-
# provenance <- cli. The source root is nobody's include path; instead each layer's target
# publishes a root of its own, <build>/layers/<layer>/, holding one link <layer> -> the
# folder, so "core/state.hpp" resolves for every target that links chute_core and
# "provenance/manifest/manifest.hpp" for none below chute_provenance: an upward include is a
# missing file. tests/layers checks that it stays so.
function(chute_layer_headers target layer)
  # A nested layer ("provenance/run") gets the root layers/provenance_run/, holding
  # provenance/run -> the folder: its siblings stay out of reach.
  string(REPLACE "/" "_" root_name ${layer})
  set(root ${PROJECT_BINARY_DIR}/layers/${root_name})
  get_filename_component(link_parent ${root}/${layer} DIRECTORY)
  file(MAKE_DIRECTORY ${link_parent})
  if(NOT IS_SYMLINK ${root}/${layer})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${layer} ${root}/${layer} SYMBOLIC)
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_include_directories(${target} PRIVATE ${root})
  else()
    target_include_directories(${target} PUBLIC ${root})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(experiments)
add_subdirectory(storage)
add_subdirectory(provenance)
add_subdirectory(cli)

add_subdirectory(bench)

if(CHUTE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
