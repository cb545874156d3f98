file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(chute ${CLI_SOURCES})
target_link_libraries(chute PRIVATE chute_provenance chute_experiments chute_storage chute_core
                      CLI11::CLI11)
# `chute plot`, `chute diff` and `chute sweep` run their plotting scripts found next to
# the binary.
add_custom_command(TARGET chute POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/chute_plot.py
          $<TARGET_FILE_DIR:chute>/chute_plot.py
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/chute_diff_plot.py
          $<TARGET_FILE_DIR:chute>/chute_diff_plot.py
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/chute_sweep_plot.py
          $<TARGET_FILE_DIR:chute>/chute_sweep_plot.py)
