#include "experiments/observables_energy.hpp"

namespace chute::experiments {

KineticEnergySample kinetic_energy(const core::Particles& p, std::uint64_t step, double time) {
  KineticEnergySample out;
  out.step = step;
  out.time = time;
  for (std::size_t i : id_order(p)) {
    if (p.frozen[i] != 0) continue;
    const double m = p.mass[i];
    const double inertia = 0.4 * m * p.radius[i] * p.radius[i];
    out.translational += 0.5 * m * p.velocity[i].squaredNorm();
    out.rotational += 0.5 * inertia * p.angular_velocity[i].squaredNorm();
  }
  return out;
}

}  // namespace chute::experiments
