// Conservation laws: energy with e = 1, mu = 0; linear and angular momentum always.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "support/two_body.hpp"

using namespace chute;

namespace {

// A planar gas of spheres (all centres at one z, velocities in the plane), so that
// collisions never push anything out of the open z direction.
core::State planar_gas(std::size_t n, double box, std::uint64_t seed) {
  core::State s = test::empty_state(box, box);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double a = box / side;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = (k % 3 == 0) ? 1.0 : 0.5;  // bidisperse, alpha = 2
    s.particles.add(k, r > 0.6 ? core::Species::coarse : core::Species::fine, false, r,
                    core::sphere_mass(r),
                    core::Vec3((k % side + 0.5) * a, (k / side + 0.5) * a, 5.0));
    s.particles.velocity[k] =
        core::Vec3(core::uniform(-2, 2, seed, k, core::Purpose::test, 0),
                   core::uniform(-2, 2, seed, k, core::Purpose::test, 1), 0.0);
  }
  return s;
}

}  // namespace

TEST_CASE("kinetic energy is conserved through many elastic frictionless collisions",
          "[core][conservation]") {
  core::State s = planar_gas(64, 16.0, 7);
  // Velocity Verlet changes the energy of one fine-fine collision by ~1e-6 of this gas's
  // energy at the production dt = 5e-5 (measured; it shrinks as dt^2, random in sign).
  // dt = 2e-6 makes the test about the contact law's conservation, not the integrator's
  // accuracy, over many collisions.
  auto params = test::no_gravity(1.0, 0.0);
  params.dt = 2e-6;
  core::Simulation sim(s, params);
  sim.evaluate_forces();
  const double e0 = sim.kinetic_energy();
  int collisions = 0, checks = 0;
  bool was_touching = false;
  for (int k = 0; k < 500000; ++k) {
    sim.step();
    const bool touching = sim.stats().touching_pairs > 0;
    if (touching && !was_touching) ++collisions;
    // compare only when no spring holds energy
    if (!touching && k % 1000 == 0) {
      ++checks;
      REQUIRE(sim.kinetic_energy() == Approx(e0).epsilon(1e-6));
    }
    was_touching = touching;
  }
  CHECK(collisions > 30);
  CHECK(checks > 20);
}

TEST_CASE("momentum is conserved to rounding with friction and damping", "[core][conservation]") {
  // A 3-D cluster far from the periodic edges, spinning and colliding inelastically.
  core::State s = test::empty_state(400.0, 400.0);
  std::uint64_t id = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int l = 0; l < 5; ++l) {
        const double r = ((i + j + l) % 4 == 0) ? 1.0 : 0.5;
        const auto k = s.particles.add(id, r > 0.6 ? core::Species::coarse : core::Species::fine,
                                       false, r, core::sphere_mass(r),
                                       core::Vec3(200 + 2.1 * i, 200 + 2.1 * j, 20 + 2.1 * l));
        for (int c = 0; c < 3; ++c) {
          s.particles.velocity[k][c] = core::uniform(-1, 1, 3, id, core::Purpose::test, c);
          s.particles.angular_velocity[k][c] =
              core::uniform(-5, 5, 3, id, core::Purpose::test, 3 + c);
        }
        // converge on the centre so that collisions happen
        s.particles.velocity[k] -= 0.5 * (s.particles.position[k] - core::Vec3(204.2, 204.2, 24.2));
        ++id;
      }
  core::Simulation sim(s, test::no_gravity(0.9, 0.5));
  sim.evaluate_forces();
  const auto m0 = test::momenta(sim.particles());
  double scale_p = 0, scale_l = 0;
  for (std::size_t k = 0; k < sim.particles().size(); ++k) {
    scale_p += sim.particles().mass[k] * sim.particles().velocity[k].norm();
    scale_l += sim.particles().mass[k] * sim.particles().velocity[k].norm() *
               sim.particles().position[k].norm();
  }
  std::size_t max_touching = 0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    max_touching = std::max(max_touching, sim.stats().touching_pairs);
  }
  const auto m1 = test::momenta(sim.particles());
  CHECK(max_touching >= 5);
  CHECK((m1.linear - m0.linear).norm() <= 1e-13 * scale_p);
  CHECK((m1.angular - m0.angular).norm() <= 1e-13 * scale_l);
}
