#include "experiments/chute_setup.hpp"

#include <cmath>
#include <numbers>

namespace chute::experiments {

PileSpec pile_spec(const provenance::Manifest& m) {
  PileSpec s;
  s.alpha = m.particles.alpha;
  s.coarse_mass_fraction = m.particles.coarse_mass_fraction;
  s.size_spread = m.particles.size_spread;
  s.seed = m.particles.seed;
  s.length = m.geometry.length;
  s.width = m.geometry.width;
  s.resting_height = m.geometry.resting_height;
  s.base_coarse_coverage = m.geometry.base_coarse_coverage;
  s.layout = parse_layout(m.initial.layout);
  return s;
}

ProfileGrid profile_grid(const provenance::Manifest& m) {
  ProfileGrid g;
  g.z_min = 0.0;
  g.z_max = 1.8 * m.geometry.resting_height + 2.0 * m.particles.alpha + 5.0;
  g.bin_width = m.output.bin_width;
  g.variance_bin_width = m.output.variance_bin_width;
  return g;
}

core::Vec3 chute_gravity(double angle_deg) {
  const double theta = angle_deg * std::numbers::pi / 180.0;
  return core::Vec3(std::sin(theta), 0.0, -std::cos(theta));
}

core::SimulationParams simulation_params(const provenance::Manifest& m, bool tilted) {
  core::SimulationParams p;
  p.contact = m.contact;
  p.dt = m.run.dt;
  p.gravity = tilted ? chute_gravity(m.run.angle_deg) : core::Vec3(0.0, 0.0, -1.0);
  // A flat frictional floor under the rough base, as a safety net (the reference LAMMPS
  // inputs use the same): nothing mobile should ever reach it.
  p.wall_z = 0.0;
  return p;
}

std::uint64_t settle_check_interval(double dt) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(0.5 / dt)));
}

SettleReport settle(core::Simulation& sim, const provenance::Manifest& m, std::uint64_t mobile,
                    const SettleProgress& progress) {
  SettleReport r;
  const std::uint64_t every = settle_check_interval(m.run.dt);
  const auto max_steps = static_cast<std::uint64_t>(std::llround(m.run.settle_max_time / m.run.dt));
  const double n = static_cast<double>(std::max<std::uint64_t>(mobile, 1));
  while (r.steps < max_steps) {
    const std::uint64_t chunk = std::min(every, max_steps - r.steps);
    sim.advance(chunk);
    r.steps += chunk;
    r.kinetic_energy_per_particle = sim.kinetic_energy() / n;
    if (progress) progress(r.steps, r.kinetic_energy_per_particle);
    if (r.kinetic_energy_per_particle < m.run.settle_kinetic_energy) {
      r.converged = true;
      break;
    }
  }
  return r;
}

}  // namespace chute::experiments
