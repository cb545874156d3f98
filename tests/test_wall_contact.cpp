// A sphere on the flat frozen wall: rolling and sliding down an incline, oblique impact.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "core/simulation.hpp"
#include "support/two_body.hpp"

using namespace chute;

namespace {

constexpr double kR = 0.5;

core::Simulation sphere_on_incline(double angle_deg, double mu) {
  const double th = angle_deg * std::numbers::pi / 180.0;
  core::SimulationParams p;
  p.contact.friction = mu;
  p.gravity = core::Vec3(std::sin(th), 0.0, -std::cos(th));
  p.wall_z = 0.0;
  const double m = core::sphere_mass(kR);
  // start at the static overlap m g cos(theta) / k_n, at rest
  const double z = kR - m * std::cos(th) / p.contact.k_n;
  core::State s = test::empty_state(50.0, 50.0);
  s.particles.add(0, core::Species::fine, false, kR, m, core::Vec3(1.0, 25.0, z));
  core::Simulation sim(s, p);
  sim.evaluate_forces();
  return sim;
}

}  // namespace

TEST_CASE("a sphere rolls without slipping below tan(theta) = 7/2 mu", "[core][wall]") {
  const double th = 30.0 * std::numbers::pi / 180.0;  // tan 30 = 0.58 < 1.75
  core::Simulation sim = sphere_on_incline(30.0, 0.5);
  sim.advance(10000);  // t = 0.5
  const double v0 = sim.particles().velocity[0].x();
  sim.advance(40000);  // t = 2.5
  const auto& p = sim.particles();
  const double accel = (p.velocity[0].x() - v0) / 2.0;
  CHECK(accel == Approx(5.0 / 7.0 * std::sin(th)).epsilon(0.01));
  // no slip: the contact point is at rest, v_x = r omega_y
  CHECK(p.angular_velocity[0].y() * kR == Approx(p.velocity[0].x()).epsilon(0.01));
}

TEST_CASE("a sphere slides above tan(theta) = 7/2 mu with g (sin - mu cos)", "[core][wall]") {
  const double th = 65.0 * std::numbers::pi / 180.0;  // tan 65 = 2.14 > 1.75
  core::Simulation sim = sphere_on_incline(65.0, 0.5);
  sim.advance(10000);
  const double v0 = sim.particles().velocity[0].x();
  sim.advance(40000);
  const double accel = (sim.particles().velocity[0].x() - v0) / 2.0;
  CHECK(accel == Approx(std::sin(th) - 0.5 * std::cos(th)).epsilon(0.01));
  // and it does slip: the contact point moves
  const auto& p = sim.particles();
  CHECK(p.velocity[0].x() - kR * p.angular_velocity[0].y() > 0.1);
}

TEST_CASE("an oblique impact in the sliding regime changes v_t and spin by the Coulomb impulse",
          "[core][wall]") {
  const double e = 0.9, mu = 0.5, vn = 1.0, vt = 5.0;
  core::SimulationParams p = test::no_gravity(e, mu);
  p.wall_z = 0.0;
  p.dt = 5e-6;  // resolves the dashpot's jumps at contact start and end (test_contact_law)
  core::State s = test::empty_state(50.0, 50.0);
  const double m = core::sphere_mass(kR);
  s.particles.add(0, core::Species::fine, false, kR, m, core::Vec3(5.0, 25.0, kR + 0.001));
  s.particles.velocity[0] = core::Vec3(vt, 0.0, -vn);
  core::Simulation sim(s, p);
  sim.evaluate_forces();
  sim.advance(20000);  // the contact lasts ~600 steps
  const auto& q = sim.particles();
  REQUIRE(q.position[0].z() > kR);  // it has left the wall
  CHECK(q.velocity[0].z() == Approx(e * vn).margin(1e-3));
  // Coulomb impulse mu (1+e) m v_n. The law caps the tangential force at mu |F_n| with F_n
  // including the dashpot, which turns attractive in the last ~2 steps of the contact; that
  // tail adds ~0.2 % to the impulse, hence the 0.5 % tolerance.
  const double dvt = mu * (1 + e) * vn;
  CHECK(vt - q.velocity[0].x() == Approx(dvt).epsilon(0.005));
  // spin about -y... the wall pushes the bottom of the sphere back: omega_y = 5/2 dvt / r
  CHECK(q.angular_velocity[0].y() == Approx(2.5 * dvt / kR).epsilon(0.005));
}
