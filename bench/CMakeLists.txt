# Each bench_<name>.cpp is one benchmark executable (never run as a test). Scripts that
# drive Chute and LAMMPS side by side live next to them.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE chute_experiments chute_storage chute_provenance chute_core)
endforeach()
# bench_engine's own start source, a tiled pile (bench/tiled_start.hpp says why).
target_sources(bench_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tiled_start.cpp)
