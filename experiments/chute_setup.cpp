#include "experiments/chute_setup.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "experiments/stepping.hpp"

namespace chute::experiments {

ProfileGrid profile_grid(const GridSpec& spec) {
  ProfileGrid g;
  g.z_min = 0.0;
  g.z_max = profile_grid_height(spec.resting_height, spec.alpha);
  g.bin_width = spec.bin_width;
  g.variance_bin_width = spec.variance_bin_width;
  return g;
}

double profile_grid_height(double resting_height, double alpha) {
  return 1.8 * resting_height + 2.0 * alpha + 5.0;
}

double resting_height_for_grid(double height, double alpha) {
  return (height - 2.0 * alpha - 5.0) / 1.8;
}

core::Vec3 chute_gravity(double angle_deg) {
  const double theta = angle_deg * std::numbers::pi / 180.0;
  return core::Vec3(std::sin(theta), 0.0, -std::cos(theta));
}

core::SimulationParams simulation_params(const ChuteModel& model, bool tilted) {
  core::SimulationParams p;
  p.contact = model.contact;
  p.dt = model.dt;
  p.gravity = tilted ? chute_gravity(model.angle_deg) : core::Vec3(0.0, 0.0, -1.0);
  // A flat frictional floor under the rough base, as a safety net (the reference LAMMPS
  // inputs use the same): nothing mobile should ever reach it.
  p.wall_z = 0.0;
  return p;
}

std::uint64_t settle_check_interval(double dt) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(0.5 / dt)));
}

std::uint64_t settle_max_steps(const SettleSpec& spec) {
  return static_cast<std::uint64_t>(std::llround(spec.max_time / spec.dt));
}

SettleReport settle(core::Simulation& sim, const SettleSpec& spec, std::uint64_t mobile,
                    const SettleProgress& progress) {
  SettleReport r;
  const std::uint64_t every = settle_check_interval(spec.dt);
  const std::uint64_t start = sim.step_count();
  const double n = static_cast<double>(std::max<std::uint64_t>(mobile, 1));
  // The energy is tested at the end of each check interval (and at max_time) only; in
  // between, advances of about half a second of wall time each report progress, so a long
  // interval (a small dt) is stopped within a second, not after its whole interval
  // (issue 28).
  SteppingPlan plan;
  plan.end = start + settle_max_steps(spec);
  plan.next_due = [&](std::uint64_t now) { return start + ((now - start) / every + 1) * every; };
  plan.max_chunk = 1'000'000'000;
  plan.chunk_seconds = 0.5;
  plan.first_chunk = std::min<std::uint64_t>(every, 64);
  plan.at_step = [&](std::uint64_t, std::uint64_t to) {
    r.steps = to - start;
    const bool check = r.steps % every == 0 || to == plan.end;
    if (!check && !progress) return;
    const double ke = sim.kinetic_energy() / n;
    if (check) {
      r.kinetic_energy_per_particle = ke;
      r.converged = ke < spec.kinetic_energy;
    }
    if (progress) progress(r.steps, ke);
  };
  plan.stop = [&] { return r.converged; };
  step_through(sim, plan);
  return r;
}

}  // namespace chute::experiments
