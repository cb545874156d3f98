// core/integrator.hpp, the engine's velocity Verlet as a unit: against the analytic path of
// a particle under a constant force and torque, its deferred closing kick against the kick
// given at once (the same bits), frozen particles, the periodic wrap's image counts, the
// rebuild flag, and constants that follow a reordering of the particles.
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "core/integrator.hpp"

using chute::core::Box;
using chute::core::Integrator;
using chute::core::Particles;
using chute::core::Species;
using chute::core::Vec3;

namespace {

bool same_bits(const Vec3& a, const Vec3& b) {
  for (int c = 0; c < 3; ++c)
    if (std::bit_cast<std::uint64_t>(a[c]) != std::bit_cast<std::uint64_t>(b[c])) return false;
  return true;
}

// Two mobile spheres under a constant force and torque, and a frozen one.
Particles three(const Box& box) {
  Particles p;
  p.add(1, Species::fine, false, 0.5, 2.0, {1.0, 1.0, 3.0});
  p.add(2, Species::coarse, false, 1.0, 16.0, {box.lx - 0.01, 2.0, 5.0});
  p.add(3, Species::fine, true, 0.5, 2.0, {4.0, 4.0, 0.5});
  p.velocity[0] = Vec3(0.3, -0.2, 1.0);
  p.velocity[1] = Vec3(2.0, 0.0, 0.0);
  p.velocity[2] = Vec3(1.0, 1.0, 1.0);  // frozen: never integrated
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.force[k] = Vec3(0.0, 0.0, -9.0 * p.mass[k]);
    p.torque[k] = Vec3(0.0, 0.1, 0.0);
  }
  return p;
}

Integrator ready(const Particles& p, double dt) {
  Integrator in;
  in.set_constants(p, dt);
  in.split().assign(std::vector<double>(p.size(), 1.0));
  return in;
}

// `steps` steps with the closing kick deferred to the next pass (the engine's way), the
// last one given at the end.
void run_deferred(Integrator& in, Particles& p, const Box& box, double dt, int steps) {
  for (int s = 0; s < steps; ++s) {
    in.kick_drift_wrap(p, box, dt, nullptr, 0.1);
    in.defer_closing_kick();  // the force stays what it was: a constant field
  }
  in.give_closing_kick(p);
}

}  // namespace

TEST_CASE("the integrator follows the exact path under a constant force and torque",
          "[core][integrator]") {
  const Box box{10.0, 8.0};
  const double dt = 1e-3;
  const int steps = 1000;
  Particles p = three(box);
  const Particles start = p;
  Integrator in = ready(p, dt);
  run_deferred(in, p, box, dt, steps);
  CHECK_FALSE(in.closing_kick_pending());
  const double t = dt * steps;
  // velocity Verlet is exact for a constant acceleration, up to rounding
  const Vec3 x0 = start.position[0], v0 = start.velocity[0];
  CHECK(p.position[0].x() == Approx(x0.x() + v0.x() * t).margin(1e-12));
  CHECK(p.position[0].z() == Approx(x0.z() + v0.z() * t - 0.5 * 9.0 * t * t).margin(1e-12));
  CHECK(p.velocity[0].z() == Approx(v0.z() - 9.0 * t).margin(1e-12));
  // spin: dw/dt = T / I, I = 0.4 m r^2
  CHECK(p.angular_velocity[0].y() == Approx(0.1 / (0.4 * 2.0 * 0.25) * t).margin(1e-12));
  // the coarse sphere crossed x = lx once: wrapped, with its image count
  CHECK(p.image_x[1] == 1);
  CHECK(p.position[1].x() >= 0.0);
  CHECK(p.position[1].x() == Approx(box.lx - 0.01 + 2.0 * t - box.lx).margin(1e-12));
  // the frozen sphere keeps its place and velocity
  CHECK(same_bits(p.position[2], start.position[2]));
  CHECK(same_bits(p.velocity[2], start.velocity[2]));
}

TEST_CASE("a deferred closing kick gives the bits of the kick given at once",
          "[core][integrator]") {
  const Box box{10.0, 8.0};
  const double dt = 2e-3;
  Particles deferred = three(box), at_once = deferred;
  Integrator a = ready(deferred, dt), b = ready(at_once, dt);
  run_deferred(a, deferred, box, dt, 50);
  for (int s = 0; s < 50; ++s) {
    b.kick_drift_wrap(at_once, box, dt, nullptr, 0.1);
    b.defer_closing_kick();
    b.give_closing_kick(at_once);  // the closing kick at the step's end
  }
  for (std::size_t k = 0; k < deferred.size(); ++k) {
    CHECK(same_bits(deferred.position[k], at_once.position[k]));
    CHECK(same_bits(deferred.velocity[k], at_once.velocity[k]));
    CHECK(same_bits(deferred.angular_velocity[k], at_once.angular_velocity[k]));
  }
}

TEST_CASE("the rebuild flag rises once a particle has moved half the skin",
          "[core][integrator]") {
  const Box box{10.0, 8.0};
  const double dt = 1e-2, skin = 0.1;
  Particles p = three(box);
  for (std::size_t k = 0; k < p.size(); ++k) p.force[k] = Vec3::Zero();
  const std::vector<Vec3> built = p.position;
  Integrator in = ready(p, dt);
  // the fastest sphere moves 0.02 per step: past 0.05 in the third step
  CHECK_FALSE(in.kick_drift_wrap(p, box, dt, built.data(), skin));
  CHECK_FALSE(in.kick_drift_wrap(p, box, dt, built.data(), skin));
  CHECK(in.kick_drift_wrap(p, box, dt, built.data(), skin));
  CHECK_FALSE(in.kick_drift_wrap(p, box, dt, nullptr, skin));  // no list: no check
}

TEST_CASE("the integrator's constants follow a reordering of the particles",
          "[core][integrator]") {
  const Box box{10.0, 8.0};
  const double dt = 1e-3;
  Particles p = three(box), q = p;
  Integrator a = ready(p, dt), b = ready(q, dt);
  const std::vector<std::size_t> order{2, 0, 1};
  q.permute(order);
  b.permute(order);
  run_deferred(a, p, box, dt, 20);
  run_deferred(b, q, box, dt, 20);
  for (std::size_t k = 0; k < order.size(); ++k) {
    CHECK(same_bits(q.position[k], p.position[order[k]]));
    CHECK(same_bits(q.angular_velocity[k], p.angular_velocity[order[k]]));
  }
}
