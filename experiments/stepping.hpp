// The one stepping loop: settling (experiments/chute_setup) and the verbs that advance a
// state and record along the way (run, resume, fork, reproduce, replay, export-lammps)
// advance to the next step something is due at, in chunks small enough that progress is
// shown and stop requests are seen often. Splitting an advance never changes the
// trajectory: core::Simulation::advance(n) is n single steps.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>

#include "core/simulation.hpp"

namespace chute::experiments {

inline constexpr std::uint64_t kProgressChunk = 500;

struct SteppingPlan {
  std::uint64_t end = 0;  // the last step to reach
  // The first step after `now` at which at_step must run (anything past `end` means none).
  std::function<std::uint64_t(std::uint64_t now)> next_due;
  // Runs after every advance, from step `from` to step `to`.
  std::function<void(std::uint64_t from, std::uint64_t to)> at_step;
  // Checked before every advance; true ends the loop early. Empty: never.
  std::function<bool()> stop;
  // The most steps one advance takes.
  std::uint64_t max_chunk = kProgressChunk;
  // > 0: each advance sized to about this much wall time at the rate the last one ran
  // (the first takes first_chunk steps), still within max_chunk and the due step.
  double chunk_seconds = 0.0;
  std::uint64_t first_chunk = 64;
};

// Steps `sim` from its current step towards plan.end; returns the step it stopped at.
std::uint64_t step_through(core::Simulation& sim, const SteppingPlan& plan);

}  // namespace chute::experiments
