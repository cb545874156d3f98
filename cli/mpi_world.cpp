#include "cli/mpi_world.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <exception>

#include "core/comm.hpp"
#include "core/simulation.hpp"
#ifdef CHUTE_WITH_MPI
#include "core/comm_mpi.hpp"
#endif

namespace chute::cli {

namespace {
bool mpi_started = false;
}

bool start_world(int* argc, char*** argv) {
#ifdef CHUTE_WITH_MPI
  if (core::launched_by_mpi()) {
    core::set_world_comm(core::start_mpi(argc, argv));
    mpi_started = true;
  }
#else
  (void)argc;
  (void)argv;
#endif
  return core::world_comm()->rank() == 0;
}

int finish_world(int code) {
  if (!mpi_started) return code;
  auto world = core::world_comm();
  // A rank failed in the middle of the engine's work (the verb has recorded it in the log
  // by now): the ranks are out of step and cannot be released or finalised cleanly, so the
  // job ends here, with the verb's exit code (mpirun's too), never 0.
  if (world->broken())
    world->abort("ending the job: a rank failed (the error above; chute log shows it)",
                 code != 0 ? code : 1);
  try {
    core::stop_simulation_service(*world);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute: rank 0: releasing the other ranks failed: %s\n", e.what());
  }
  core::set_world_comm(nullptr);
#ifdef CHUTE_WITH_MPI
  core::finish_mpi();
#endif
  return code;
}

int follow() {
  // Stopping is the leader's decision: it checkpoints and then releases the ranks, so a
  // SIGTERM from mpirun or Slurm must not end a follower in the middle of a step.
  std::signal(SIGTERM, SIG_IGN);
  std::signal(SIGINT, SIG_IGN);
  auto world = core::world_comm();
  int code = 0;
  try {
    core::serve_simulations(world);
  } catch (const std::exception& e) {
    if (!world->broken()) world->abort(std::string("follower failed: ") + e.what(), 70);
    // A failure inside a step (here or on another rank): rank 0 learns it too, records it
    // and ends the job (finish_world). Exiting here first would let mpirun kill rank 0
    // before it has written the log, so wait for that.
    std::fprintf(stderr, "chute: rank %d: %s\n", world->rank(), e.what());
    std::fflush(stderr);
    for (;;) pause();
  }
  core::set_world_comm(nullptr);
#ifdef CHUTE_WITH_MPI
  core::finish_mpi();
#endif
  return code;
}

}  // namespace chute::cli
