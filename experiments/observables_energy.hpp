// Kinetic energy of the mobile particles, split into translational and rotational parts.
#pragma once

#include <cstdint>

#include "core/state.hpp"
#include "experiments/observables.hpp"

namespace chute::experiments {

// (1/2) m |v|^2 and (1/2) I |w|^2 with I = (2/5) m r^2 (solid spheres), summed in id order
// over the mobile particles. The engine's Simulation::kinetic_energy() is the same total;
// this function also gives the split, and its bits do not depend on memory order.
KineticEnergySample kinetic_energy(const core::Particles& particles, std::uint64_t step,
                                   double time);

}  // namespace chute::experiments
