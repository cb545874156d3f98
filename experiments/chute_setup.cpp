#include "experiments/chute_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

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
  const std::uint64_t max_steps = settle_max_steps(spec);
  const double n = static_cast<double>(std::max<std::uint64_t>(mobile, 1));
  // Each check interval is stepped in pieces of about half a second of wall time, with a
  // progress report after each: a long interval (a small dt) is then stopped within a
  // second, not after its whole interval (issue 28). Splitting advance() changes no bit:
  // the state carries over (a run's samples and checkpoints split it the same way); the
  // energy is still tested at the interval's end only, as before.
  std::uint64_t piece = std::min<std::uint64_t>(every, 64);
  while (r.steps < max_steps) {
    const std::uint64_t chunk = std::min(every, max_steps - r.steps);
    for (std::uint64_t done = 0; done < chunk;) {
      const std::uint64_t n_steps = std::min(piece, chunk - done);
      const auto t0 = std::chrono::steady_clock::now();
      sim.advance(n_steps);
      done += n_steps;
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (done < chunk) {
        if (progress) progress(r.steps + done, sim.kinetic_energy() / n);
        // The next piece: about half a second at the rate just measured.
        const double per_step = seconds / static_cast<double>(n_steps);
        piece = per_step > 0.0 ? static_cast<std::uint64_t>(std::clamp(0.5 / per_step, 1.0, 1e9))
                               : piece * 2;
      }
    }
    r.steps += chunk;
    r.kinetic_energy_per_particle = sim.kinetic_energy() / n;
    if (progress) progress(r.steps, r.kinetic_energy_per_particle);
    if (r.kinetic_energy_per_particle < spec.kinetic_energy) {
      r.converged = true;
      break;
    }
  }
  return r;
}

}  // namespace chute::experiments
