// Main of the MPI tests in which every rank runs the test body (tests/mpi/test_rank_part.cpp:
// the rank part's collectives, called by every rank alike, as the engine calls them),
// unlike tests/mpi/main.cpp, where rank 0 alone runs the tests and the others follow its
// engines. Every rank's Catch2 session runs and any rank's failure fails the job (mpirun's
// exit code). Rank 0 reports as usual; the ranks beyond it report to a file of their own,
// which a rank that failed copies to stderr, so a failure on rank 3 alone says what failed
// instead of only failing the job.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/comm_mpi.hpp"

int main(int argc, char** argv) {
  const bool mpi = chute::core::launched_by_mpi();
  if (mpi) chute::core::set_world_comm(chute::core::start_mpi(&argc, &argv));
  auto world = chute::core::world_comm();
  const int rank = world->rank();
  std::vector<char*> args(argv, argv + argc);
  std::string out = "--out", null = "/dev/null", colour = "--use-colour", no = "no";
  std::string report;  // this rank's report file, beyond rank 0
  if (rank != 0) {
    // No early return on a failure here: every rank must reach the collective below.
    std::string name = (std::filesystem::temp_directory_path() / "chute-spmd-rank-XXXXXX").string();
    const int fd = mkstemp(name.data());
    if (fd >= 0) {
      close(fd);
      report = name;
    } else {
      std::cerr << "rank " << rank << ": no report file in " << name << "; reporting nothing\n";
    }
    args.push_back(out.data());
    args.push_back(report.empty() ? null.data() : report.data());
    args.push_back(colour.data());
    args.push_back(no.data());
  }
  const int code = Catch::Session().run(static_cast<int>(args.size()), args.data());
  if (!report.empty()) {
    if (code != 0) {
      std::ostringstream text;
      text << std::ifstream(report).rdbuf();
      std::cerr << "---- rank " << rank << " failed; its report:\n"
                << text.str() << "---- end of rank " << rank << "'s report\n";
    }
    std::remove(report.c_str());
  }
  // every rank's verdict: the job fails if any rank's did
  const std::uint64_t worst = world->max(static_cast<std::uint64_t>(code != 0));
  chute::core::set_world_comm(nullptr);
  world.reset();
  if (mpi) chute::core::finish_mpi();
  return worst != 0 ? 1 : 0;
}
