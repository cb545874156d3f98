#include "provenance/run/state_guard.hpp"

#include <string>

#include "core/state_check.hpp"

namespace chute::provenance {

void guard_state(const core::Simulation& sim) {
  // checked where the particles are, without gathering the state onto the leader
  const auto problem = sim.first_unsound_particle();
  if (!problem) return;
  throw UnsoundStateError(
      "unsound state at step " + std::to_string(sim.step_count()) + ": particle " +
      std::to_string(problem->id) + " " + problem->what +
      "; the run is stopped and this state is not checkpointed (a smaller run.dt, softer "
      "contacts or a sounder start may help)");
}

}  // namespace chute::provenance
