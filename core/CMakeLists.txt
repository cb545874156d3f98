file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(chute_core STATIC ${CORE_SOURCES})
chute_layer_headers(chute_core core)
# The bottom layer: the engine uses nothing of Chute's.
target_link_libraries(chute_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX OpenSSL::Crypto)
