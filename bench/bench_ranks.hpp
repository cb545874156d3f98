// The MPI frame of a benchmark: under an MPI launcher rank 0 runs `lead` over all ranks,
// the others follow its engines (core::serve_simulations) as `chute`'s followers do; a plain
// start is one rank.
#pragma once

#include "core/comm.hpp"
#ifdef CHUTE_WITH_MPI
#include "core/comm_mpi.hpp"
#endif
#include "core/simulation.hpp"

namespace chute::bench {

template <class Lead>
int run_on_ranks(int argc, char** argv, Lead&& lead) {
#ifdef CHUTE_WITH_MPI
  const bool mpi = core::launched_by_mpi();
  if (mpi) core::set_world_comm(core::start_mpi(&argc, &argv));
#endif
  auto world = core::world_comm();
  int code = 0;
  if (world->rank() == 0) {
    code = lead(argc, argv);
    core::stop_simulation_service(*world);
  } else {
    core::serve_simulations(world);
  }
  core::set_world_comm(nullptr);
  world.reset();
#ifdef CHUTE_WITH_MPI
  if (mpi) core::finish_mpi();
#endif
  return code;
}

}  // namespace chute::bench
