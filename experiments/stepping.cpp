#include "experiments/stepping.hpp"

#include <algorithm>
#include <chrono>

namespace chute::experiments {

std::uint64_t step_through(core::Simulation& sim, const SteppingPlan& plan) {
  const bool timed = plan.chunk_seconds > 0.0;
  std::uint64_t chunk = timed ? std::min(plan.first_chunk, plan.max_chunk) : plan.max_chunk;
  chunk = std::max<std::uint64_t>(chunk, 1);
  while (sim.step_count() < plan.end && !(plan.stop && plan.stop())) {
    const std::uint64_t now = sim.step_count();
    const std::uint64_t due = plan.next_due ? plan.next_due(now) : plan.end;
    // A due step not after now would stall the loop: the next step is the earliest possible.
    // (chunk is capped by what is left, so now + chunk cannot overflow past plan.end.)
    const std::uint64_t target =
        std::min(std::max(due, now + 1), now + std::min(chunk, plan.end - now));
    const auto t0 = std::chrono::steady_clock::now();
    sim.advance(target - now);
    if (timed) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double per_step = seconds / static_cast<double>(target - now);
      // The next chunk: about chunk_seconds at the rate just measured.
      chunk = per_step > 0.0 ? static_cast<std::uint64_t>(std::clamp(
                                   plan.chunk_seconds / per_step, 1.0,
                                   static_cast<double>(plan.max_chunk)))
                             : std::min(plan.max_chunk / 2, chunk) * 2;
      chunk = std::max<std::uint64_t>(chunk, 1);
    }
    if (plan.at_step) plan.at_step(now, target);
  }
  return sim.step_count();
}

}  // namespace chute::experiments
