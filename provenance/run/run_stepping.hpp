// The one stepping loop of the verbs that advance a state and record along the way (run,
// resume, fork, reproduce, replay, export-lammps): advance to the next step something is
// due at, never more than kProgressChunk steps at once so that progress is shown and stop
// requests are seen often. Splitting an advance never changes the trajectory:
// core::Simulation::advance(n) is n single steps.
#pragma once

#include <cstdint>
#include <functional>

#include "core/simulation.hpp"

namespace chute::provenance {

inline constexpr std::uint64_t kProgressChunk = 500;

struct SteppingPlan {
  std::uint64_t end = 0;  // the last step to reach
  // The first step after `now` at which at_step must run (anything past `end` means none).
  std::function<std::uint64_t(std::uint64_t now)> next_due;
  // Runs after every advance, from step `from` to step `to`.
  std::function<void(std::uint64_t from, std::uint64_t to)> at_step;
  // Checked before every advance; true ends the loop early. Empty: never.
  std::function<bool()> stop;
};

// Steps `sim` from its current step towards plan.end; returns the step it stopped at.
std::uint64_t step_through(core::Simulation& sim, const SteppingPlan& plan);

}  // namespace chute::provenance
