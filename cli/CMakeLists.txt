file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(chute ${CLI_SOURCES})
target_link_libraries(chute PRIVATE chute_experiments chute_storage chute_provenance chute_core
                      CLI11::CLI11)
