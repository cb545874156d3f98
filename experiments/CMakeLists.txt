file(GLOB EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(chute_experiments STATIC ${EXPERIMENTS_SOURCES})
chute_layer_headers(chute_experiments experiments)
# Physics set-ups and observables on top of the engine; no I/O, no manifest.
target_link_libraries(chute_experiments PUBLIC chute_core)
