// Main of the MPI tests (tests/mpi/): under mpirun, rank 0 runs the Catch2 session while
// the other ranks follow its engines; alone it is an ordinary one-process test binary.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "core/comm.hpp"
#include "core/comm_mpi.hpp"
#include "core/simulation.hpp"
#include "experiments/sampling_sums.hpp"

int main(int argc, char** argv) {
  chute::experiments::register_sampling_sums();
  const bool mpi = chute::core::launched_by_mpi();
  if (mpi) chute::core::set_world_comm(chute::core::start_mpi(&argc, &argv));
  auto world = chute::core::world_comm();
  int code = 0;
  if (world->rank() == 0) {
    code = Catch::Session().run(argc, argv);
    chute::core::stop_simulation_service(*world);
  } else {
    chute::core::serve_simulations(world);
  }
  chute::core::set_world_comm(nullptr);
  world.reset();
  if (mpi) chute::core::finish_mpi();
  return code;
}
