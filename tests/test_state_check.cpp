// The finite-state scan (core/state_check.hpp) and the driver's guard built on it: a state
// with a NaN, an infinity or an exploding particle is found, and the smallest such id is
// named whatever the engine's memory order.
#include <catch2/catch.hpp>

#include <limits>

#include "core/state_check.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;

namespace {

core::Particles resting(std::size_t n) {
  core::Particles p;
  for (std::size_t k = 0; k < n; ++k)
    p.add(100 + k, core::Species::fine, k == 0, 0.5, core::sphere_mass(0.5),
          core::Vec3(1.0 * k, 0.0, 1.0));
  return p;
}

}  // namespace

TEST_CASE("a sound state has no unsound particle", "[core][state_check][hardening]") {
  CHECK_FALSE(core::first_unsound_particle(resting(5), 1e-4, 0.0));
}

TEST_CASE("non-finite values are found, the smallest id first", "[core][state_check][hardening]") {
  core::Particles p = resting(6);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.velocity[4].y() = nan;
  p.torque[2].z() = std::numeric_limits<double>::infinity();
  auto bad = core::first_unsound_particle(p, 1e-4, 0.0);
  REQUIRE(bad);
  CHECK(bad->id == 102);
  CHECK(bad->what == "non-finite torque");
  // Memory order does not matter: reversed, the answer is the same particle.
  p.permute({5, 4, 3, 2, 1, 0});
  bad = core::first_unsound_particle(p, 1e-4, 0.0);
  REQUIRE(bad);
  CHECK(bad->id == 102);
}

TEST_CASE("exploding particles are found", "[core][state_check][hardening]") {
  core::Particles p = resting(3);
  p.velocity[2] = core::Vec3(1e300, 0.0, 0.0);
  auto bad = core::first_unsound_particle(p, 1e-4, 0.0);
  REQUIRE(bad);
  CHECK(bad->id == 102);
  CHECK_THAT(bad->what, Contains("radii per step"));

  core::Particles q = resting(3);
  q.position[1].z() = -0.6;  // centre more than a radius below the floor z = 0
  bad = core::first_unsound_particle(q, 1e-4, 0.0);
  REQUIRE(bad);
  CHECK(bad->id == 101);
  CHECK_THAT(bad->what, Contains("below the floor"));
  // Without a floor there is nothing to pass through.
  CHECK_FALSE(core::first_unsound_particle(q, 1e-4, std::nullopt));
  // A frozen particle never moves: only its numbers are checked.
  core::Particles f = resting(2);
  f.position[0].z() = -5.0;
  CHECK_FALSE(core::first_unsound_particle(f, 1e-4, 0.0));
}
