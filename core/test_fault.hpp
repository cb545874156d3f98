// A test-only fault, so the tests can make one rank of a run fail at a known point (there
// is no other deterministic way to make a follower throw). Set by the environment variable
// CHUTE_TEST_RANK_FAILURE, read here and nowhere else; unset (the default) nothing happens.
// It is not part of a manifest, so it never enters a run id, and it changes no arithmetic:
// a run that does not fail is the same bits with or without it.
//
//   CHUTE_TEST_RANK_FAILURE=R:S          rank R throws as it starts step S (S -> S+1), in
//                                        the middle of the ranks' common work
//   CHUTE_TEST_RANK_FAILURE=R:S:prepare  rank R throws while preparing the advance call
//                                        that would take step S, before the ranks compute
#pragma once

#include <cstdint>

namespace chute::core {

enum class FaultPoint { step, prepare };

// Throws std::runtime_error("test failure injected ...") if the variable asks `rank` to
// fail at `where` for a step in [first, first + steps); throws std::invalid_argument naming
// the variable and the expected form if its value is malformed.
void test_fault(int rank, std::uint64_t first, std::uint64_t steps, FaultPoint where);

}  // namespace chute::core
