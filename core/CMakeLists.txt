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
