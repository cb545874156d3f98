// Binary collisions against the analytic linear spring-dashpot: restitution and duration.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <numbers>

#include "core/contact_law.hpp"
#include "core/simulation.hpp"
#include "support/two_body.hpp"

using namespace chute;

namespace {

struct Collision {
  double restitution;
  double duration;
  double expected_duration;
};

// Two spheres approach head-on along x at relative speed 1 and separate again.
Collision head_on(double r1, double r2, double dt) {
  core::State s = test::empty_state();
  const double gap = 0.01;
  s.particles.add(0, core::Species::fine, false, r1, core::sphere_mass(r1),
                  core::Vec3(100.0 - r1 - gap, 100.0, 10.0));
  s.particles.add(1, core::Species::coarse, false, r2, core::sphere_mass(r2),
                  core::Vec3(100.0 + r2 + gap, 100.0, 10.0));
  s.particles.velocity[0] = core::Vec3(0.5, 0, 0);
  s.particles.velocity[1] = core::Vec3(-0.5, 0, 0);
  auto params = test::no_gravity(0.9, 0.5);
  params.dt = dt;
  core::Simulation sim(s, params);
  sim.evaluate_forces();
  std::uint64_t touching_steps = 0;
  bool started = false;
  for (int k = 0; k < 10'000'000; ++k) {
    sim.step();
    const bool touching = sim.stats().touching_pairs > 0;
    if (touching) {
      started = true;
      ++touching_steps;
    } else if (started) {
      break;
    }
  }
  const core::State end = sim.state();
  const double v_rel = end.particles.velocity[1].x() - end.particles.velocity[0].x();
  const double m_eff =
      core::effective_mass(core::sphere_mass(r1), core::sphere_mass(r2), false, false);
  return {v_rel / 1.0, static_cast<double>(touching_steps) * params.dt,
          core::collision_time(params.contact, m_eff)};
}

}  // namespace

// fine-fine, fine-coarse and coarse-coarse at alpha = 8
const double kRadii[3][2] = {{0.5, 0.5}, {0.5, 4.0}, {4.0, 4.0}};

TEST_CASE("head-on collisions have restitution 0.9 for every species pair", "[core][contact]") {
  // The dashpot force jumps from 0 to eta v when a contact opens and closes; resolving that
  // jump in whole steps makes an error of order eta v dt / m_eff in the rebound speed
  // (2e-3 for two fines at the production dt 5e-5, the same in LAMMPS). At dt = 5e-6 the
  // law itself is measured.
  const double dt = 5e-6;
  for (const auto& rr : kRadii) {
    const Collision c = head_on(rr[0], rr[1], dt);
    INFO("radii " << rr[0] << ", " << rr[1]);
    CHECK(c.restitution == Approx(0.9).margin(1e-3));
    // The contact is resolved in whole steps: its measured length is within one step.
    CHECK(std::fabs(c.duration - c.expected_duration) <= dt * 1.0001);
  }
}

TEST_CASE("at the production time step the rebound converges to e at first order in dt",
          "[core][contact]") {
  for (const auto& rr : kRadii) {
    const double coarse = std::fabs(head_on(rr[0], rr[1], 5e-5).restitution - 0.9);
    const double fine = std::fabs(head_on(rr[0], rr[1], 5e-6).restitution - 0.9);
    INFO("radii " << rr[0] << ", " << rr[1] << ": |e - 0.9| = " << coarse << " at dt 5e-5, " << fine
                  << " at dt 5e-6");
    CHECK(coarse < 3e-3);
    CHECK(fine <= coarse);
  }
}

TEST_CASE("collision time matches pi / sqrt(k/m - (eta/2m)^2)", "[core][contact]") {
  core::ContactParams c;
  const double m = core::sphere_mass(0.5) / 2.0;
  const double eta = c.damping_factor() * std::sqrt(c.k_n * m);
  const double expected = std::numbers::pi / std::sqrt(c.k_n / m - std::pow(eta / (2 * m), 2));
  CHECK(core::collision_time(c, m) == Approx(expected).epsilon(1e-14));
  // and the damping factor gives back e through exp(-eta t_c / 2m)
  CHECK(std::exp(-eta * expected / (2 * m)) == Approx(0.9).epsilon(1e-12));
}

TEST_CASE("contact parameters are validated with the key named", "[core][contact]") {
  core::ContactParams c;
  CHECK(c.validate().empty());
  c.restitution = 1.5;
  CHECK(c.validate().find("restitution") != std::string::npos);
  c = {};
  c.k_n = -1;
  CHECK(c.validate().find("k_n") != std::string::npos);
}

TEST_CASE("every contact parameter refuses NaN, infinities and values outside its one stated range",
          "[core][contact]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const core::ContactParamRule& rule : core::kContactParamRules) {
    INFO(rule.name);
    const std::string message =
        "ContactParams::" + std::string(rule.name) + " must be " + std::string(rule.expected);
    for (double bad : {nan, inf, -inf, -1.0}) {
      core::ContactParams c;
      c.*rule.field = bad;
      CHECK_FALSE(rule.allowed(bad));
      CHECK(c.validate().find(message) == 0);
    }
    // the defaults (the paper's law) pass every rule
    CHECK(rule.allowed(core::ContactParams{}.*rule.field));
  }
  core::ContactParams c;
  c.restitution = 1.0;  // the closed end of (0, 1]
  CHECK(c.validate().empty());
  c.restitution = 0.0;
  CHECK(c.validate().find("ContactParams::restitution must be a float in (0, 1]") == 0);
}
