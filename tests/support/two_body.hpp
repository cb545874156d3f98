// Small hand-built systems for the physics tests.
#pragma once

#include <Eigen/Geometry>

#include "core/simulation.hpp"
#include "core/state.hpp"

namespace chute::test {

// A periodic box large enough that nothing in the middle interacts across it.
inline core::State empty_state(double lx = 200.0, double ly = 200.0) {
  core::State s;
  s.box = {lx, ly};
  return s;
}

inline core::SimulationParams no_gravity(double e = 0.9, double mu = 0.5) {
  core::SimulationParams p;
  p.contact.restitution = e;
  p.contact.friction = mu;
  p.gravity = core::Vec3::Zero();
  p.dt = 5e-5;
  return p;
}

// Linear momentum and total angular momentum about the origin (orbital + spin).
struct Momenta {
  core::Vec3 linear = core::Vec3::Zero();
  core::Vec3 angular = core::Vec3::Zero();
};
inline Momenta momenta(const core::Particles& p) {
  Momenta m;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    const core::Vec3 mv = p.mass[k] * p.velocity[k];
    m.linear += mv;
    m.angular += p.position[k].cross(mv) +
                 0.4 * p.mass[k] * p.radius[k] * p.radius[k] * p.angular_velocity[k];
  }
  return m;
}

}  // namespace chute::test
