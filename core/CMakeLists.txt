file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The MPI communicator exists only in a build with MPI; without it every run is one rank.
if(NOT CHUTE_WITH_MPI)
  list(REMOVE_ITEM CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/comm_mpi.cpp)
endif()
add_library(chute_core STATIC ${CORE_SOURCES})
chute_layer_headers(chute_core core)
# The bottom layer: the engine uses nothing of Chute's.
target_link_libraries(chute_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX OpenSSL::Crypto)
if(CHUTE_WITH_MPI)
  target_link_libraries(chute_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(chute_core PUBLIC CHUTE_WITH_MPI=1)
endif()
# The batched contact law (core/contact_batch*.cpp) is built three times: for the baseline
# target and, where the compiler targets x86-64, for AVX2 and for AVX-512F, chosen at run
# time. All give the same bits; AVX2 gives four lanes per instruction, AVX-512 eight. Never
# -mfma: no contraction anywhere.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/contact_batch_avx2.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/contact_batch_avx512.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/contact_batch_generic.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/contact_batch_avx2.cpp APPEND PROPERTY
    COMPILE_OPTIONS -mavx2)
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/contact_batch_avx512.cpp APPEND PROPERTY
    COMPILE_OPTIONS -mavx512f)
  target_compile_definitions(chute_core PRIVATE CHUTE_BATCH_AVX2=1 CHUTE_BATCH_AVX512=1)
endif()
