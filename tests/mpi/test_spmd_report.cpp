// The SPMD main's own check (tests/mpi/spmd_main.cpp): a failure on one rank beyond 0 must
// come out with that rank's report. Hidden ([.]): only the CTest entry that expects the
// failure runs it, and passes when the job's output names rank 1's failed assertion.
#include <catch2/catch.hpp>

#include "core/comm.hpp"

TEST_CASE("spmd: a failure on rank 1 alone is reported with its text", "[.][spmd-report]") {
  const int rank = chute::core::world_comm()->rank();
  const int expected = rank == 1 ? -1 : rank;  // rank 1 alone fails
  CHECK(rank == expected);
}
