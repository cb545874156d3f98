// A scan for states a run must not continue from or record: a non-finite number anywhere
// in a particle, or a particle that is exploding (moving more than its radius in one time
// step, which contact detection cannot follow, or through the floor). The engine does not
// check its own arithmetic; the run driver calls this on its deterministic schedule.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/state.hpp"

namespace chute::core {

struct ParticleProblem {
  std::uint64_t id = 0;
  std::string what;  // e.g. "non-finite velocity", "moves 3.1 radii per step"
};

// The problem of the particle with the smallest id that has one (so the answer does not
// depend on the engine's memory order), or nullopt. `floor_z`, if set, is the flat wall:
// a mobile particle whose centre is below it by more than its radius has passed through.
std::optional<ParticleProblem> first_unsound_particle(const Particles& p, double dt,
                                                      std::optional<double> floor_z);
// The same over particles [0, count) of p only (a rank's owned particles, its ghosts after).
std::optional<ParticleProblem> first_unsound_particle(const Particles& p, std::size_t count,
                                                      double dt, std::optional<double> floor_z);

}  // namespace chute::core
