file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(chute_core STATIC ${CORE_SOURCES})
target_include_directories(chute_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(chute_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX OpenSSL::Crypto)
