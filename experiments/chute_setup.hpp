// From a chute's description to a running chute: the engine parameters, settling and tilt.
//
// The options here are this layer's own small structs, not a manifest: experiments/ sits
// below provenance/ (README "Architecture"), and a benchmark or a test that only wants to
// settle a pile should not have to invent a whole run's record to do it. The manifest's
// adapters (provenance/manifest/manifest_adapters.hpp) fill these from a Manifest.
#pragma once

#include <cstdint>
#include <functional>

#include "core/contact_law.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/profiles.hpp"

namespace chute::experiments {

// The physics of a chute: contact law, time step and incline angle.
struct ChuteModel {
  core::ContactParams contact;
  double dt = 5.0e-5;
  double angle_deg = 22.0;
};

// Gravity g (sin theta, 0, -cos theta) for the chute angle; (0, 0, -1) when settling.
core::Vec3 chute_gravity(double angle_deg);

// Engine parameters of the model, with gravity tilted to the chute angle or vertical.
core::SimulationParams simulation_params(const ChuteModel& model, bool tilted);

// What fixes a run's profile grid: the pile's size and the bin widths.
struct GridSpec {
  double resting_height = 20.0;
  double alpha = 2.0;
  double bin_width = 0.01;
  double variance_bin_width = 0.5;
};

// The z grid of every profile of a run: fixed up front so all samples share one grid,
// [0, profile_grid_height). Flowing piles dilate by 10-20 %, which leaves room to spare.
ProfileGrid profile_grid(const GridSpec& spec);

// The grid's height, 1.8 resting_height + 2 alpha + 5 (d): the one statement of the rule.
double profile_grid_height(double resting_height, double alpha);

// Its inverse: the resting height whose grid is `height` high.
double resting_height_for_grid(double height, double alpha);

// The rule as the manifest error messages spell it.
inline constexpr const char* kProfileGridRule =
    "1.8 geometry.resting_height + 2 particles.alpha + 5";

// The kinetic energy per mobile particle (m g d) below which a pile counts as settled,
// unless a run says otherwise (the manifest's run.settle_kinetic_energy defaults to it).
inline constexpr double kSettledKineticEnergy = 1.0e-4;

struct SettleSpec {
  double dt = 5.0e-5;      // the settling step
  double max_time = 20.0;  // upper bound on the settling stage, time units
  double kinetic_energy = kSettledKineticEnergy;
};

// Settling ends at the first check (every `settle_check_interval` steps) where the kinetic
// energy per mobile particle is below spec.kinetic_energy, or at spec.max_time. Both
// depend only on the state, so the flow starts at the same step in every run of a spec.
struct SettleReport {
  std::uint64_t steps = 0;
  double kinetic_energy_per_particle = 0.0;
  bool converged = false;
};
using SettleProgress = std::function<void(std::uint64_t step, double ke_per_particle)>;
SettleReport settle(core::Simulation& sim, const SettleSpec& spec, std::uint64_t mobile,
                    const SettleProgress& progress = {});

// Steps between settling checks: 0.5 time units.
std::uint64_t settle_check_interval(double dt);

// The number of settling steps at most: spec.max_time in steps of spec.dt.
std::uint64_t settle_max_steps(const SettleSpec& spec);

}  // namespace chute::experiments
