#include "core/state_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace chute::core {
namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

std::optional<std::string> problem_of(const Particles& p, std::size_t k, double dt,
                                      std::optional<double> floor_z) {
  if (!std::isfinite(p.radius[k]) || !(p.radius[k] > 0.0)) return "radius not finite and > 0";
  if (!std::isfinite(p.mass[k]) || !(p.mass[k] > 0.0)) return "mass not finite and > 0";
  if (!finite(p.position[k])) return "non-finite position";
  if (!finite(p.velocity[k])) return "non-finite velocity";
  if (!finite(p.angular_velocity[k])) return "non-finite angular velocity";
  if (!finite(p.force[k])) return "non-finite force";
  if (!finite(p.torque[k])) return "non-finite torque";
  if (p.frozen[k]) return std::nullopt;
  const double per_step = p.velocity[k].norm() * dt / p.radius[k];
  if (!(per_step <= 1.0)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "moves %.3g radii per step (speed %.3g)", per_step,
                  p.velocity[k].norm());
    return std::string(buf);
  }
  if (floor_z && p.position[k].z() < *floor_z - p.radius[k]) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "below the floor (z = %.6g)", p.position[k].z());
    return std::string(buf);
  }
  return std::nullopt;
}

}  // namespace

std::optional<ParticleProblem> first_unsound_particle(const Particles& p, double dt,
                                                      std::optional<double> floor_z) {
  return first_unsound_particle(p, p.size(), dt, floor_z);
}

std::optional<ParticleProblem> first_unsound_particle(const Particles& p, std::size_t count,
                                                      double dt, std::optional<double> floor_z) {
  std::optional<ParticleProblem> first;
  for (std::size_t k = 0; k < std::min(count, p.size()); ++k) {
    if (first && p.id[k] > first->id) continue;
    if (auto what = problem_of(p, k, dt, floor_z)) first = ParticleProblem{p.id[k], *what};
  }
  return first;
}

}  // namespace chute::core
