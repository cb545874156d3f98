// From a manifest to a running chute: the pile, the engine parameters, settling and tilt.
#pragma once

#include <cstdint>
#include <functional>

#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/profiles.hpp"
#include "provenance/manifest.hpp"

namespace chute::experiments {

PileSpec pile_spec(const provenance::Manifest& m);

// Gravity g (sin theta, 0, -cos theta) for the chute angle; (0, 0, -1) when settling.
core::Vec3 chute_gravity(double angle_deg);

// Engine parameters of the manifest, with gravity tilted to the chute angle or vertical.
core::SimulationParams simulation_params(const provenance::Manifest& m, bool tilted);

// The z grid of every profile of a run: fixed from the manifest so all samples share one
// grid, [0, 1.8 resting_height + 2 alpha + 5). Flowing piles dilate by 10-20 %, which
// leaves room to spare.
ProfileGrid profile_grid(const provenance::Manifest& m);

// Settling ends at the first check (every `check_every` steps) where the kinetic energy per
// mobile particle is below the manifest's threshold, or at settle_max_time. Both depend
// only on the state, so the flow starts at the same step in every run of the manifest.
struct SettleReport {
  std::uint64_t steps = 0;
  double kinetic_energy_per_particle = 0.0;
  bool converged = false;
};
using SettleProgress = std::function<void(std::uint64_t step, double ke_per_particle)>;
SettleReport settle(core::Simulation& sim, const provenance::Manifest& m, std::uint64_t mobile,
                    const SettleProgress& progress = {});

// Steps between settling checks: 0.5 time units.
std::uint64_t settle_check_interval(double dt);

}  // namespace chute::experiments
