#include "provenance/run/run_stepping.hpp"

#include <algorithm>

namespace chute::provenance {

std::uint64_t step_through(core::Simulation& sim, const SteppingPlan& plan) {
  while (sim.step_count() < plan.end && !(plan.stop && plan.stop())) {
    const std::uint64_t now = sim.step_count();
    const std::uint64_t due = plan.next_due ? plan.next_due(now) : plan.end;
    // A due step not after now would stall the loop: the next step is the earliest possible.
    const std::uint64_t target = std::min({std::max(due, now + 1), plan.end, now + kProgressChunk});
    sim.advance(target - now);
    if (plan.at_step) plan.at_step(now, target);
  }
  return sim.step_count();
}

}  // namespace chute::provenance
