file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(chute ${CLI_SOURCES})
chute_layer_headers(chute cli)
target_link_libraries(chute PRIVATE chute_provenance chute_experiments chute_storage chute_core
                      CLI11::CLI11)
# `chute plot`, `chute diff` and `chute sweep` run their plotting scripts found next to
# the binary. configure_file copies them at configure time and again whenever one changes
# (CMake re-runs itself when a configured file's source is edited).
foreach(script chute_plot.py chute_diff_plot.py chute_sweep_plot.py chute_campaign_plot.py
               chute_bursts_plot.py chute_ensemble_plot.py)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/${script} ${CMAKE_CURRENT_BINARY_DIR}/${script}
                 COPYONLY)
endforeach()
