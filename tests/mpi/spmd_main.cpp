// Main of the MPI tests in which every rank runs the test body (tests/mpi/test_rank_part.cpp:
// the rank part's collectives, called by every rank alike, as the engine calls them),
// unlike tests/mpi/main.cpp, where rank 0 alone runs the tests and the others follow its
// engines. Every rank's Catch2 session runs; the ranks beyond 0 report to /dev/null, and
// any rank's failure fails the job (mpirun's exit code).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/comm_mpi.hpp"

int main(int argc, char** argv) {
  const bool mpi = chute::core::launched_by_mpi();
  if (mpi) chute::core::set_world_comm(chute::core::start_mpi(&argc, &argv));
  auto world = chute::core::world_comm();
  std::vector<char*> args(argv, argv + argc);
  std::string out = "--out", null = "/dev/null";
  if (world->rank() != 0) {
    args.push_back(out.data());
    args.push_back(null.data());
  }
  const int code = Catch::Session().run(static_cast<int>(args.size()), args.data());
  // every rank's verdict: the job fails if any rank's did
  const std::uint64_t worst = world->max(static_cast<std::uint64_t>(code != 0));
  chute::core::set_world_comm(nullptr);
  world.reset();
  if (mpi) chute::core::finish_mpi();
  return worst != 0 ? 1 : 0;
}
