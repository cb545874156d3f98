// The run driver's finite-state guard: called after every chunk the driver advances (its
// schedule is deterministic: profile, checkpoint and progress steps), before anything of
// that state is recorded, so a run whose numbers turn NaN or explode stops with a Failed
// record naming the step and the first particle, and no checkpoint of that state exists.
#pragma once

#include <stdexcept>

#include "core/simulation.hpp"

namespace chute::provenance {

// The state of a run went non-finite or exploded.
class UnsoundStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws UnsoundStateError("step N: particle ID has WHAT; ...") if the engine's particles
// fail core::first_unsound_particle.
void guard_state(const core::Simulation& sim);

}  // namespace chute::provenance
