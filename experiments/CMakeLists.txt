file(GLOB EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(chute_experiments STATIC ${EXPERIMENTS_SOURCES})
target_link_libraries(chute_experiments PUBLIC chute_core chute_provenance)
