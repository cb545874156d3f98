// The engine's two neighbour lists (core/pair_lists.hpp) inside the engine: the thin inner list the
// steps use, chosen from the outer Verlet list and rebuilt from it, never misses a touching
// pair, however often either list is rebuilt; its skin follows the flow (it grows in the
// agitated pile, shrinks where particles barely move); and it changes no bit of the
// trajectory.
#include <catch2/catch.hpp>

#include <cstddef>
#include <string>

#include "core/digest.hpp"
#include "core/neighbor_list.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

core::SimulationParams tilted(double skin) {
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(22.0);
  p.wall_z = 0.0;
  p.skin = skin;
  return p;
}

// Every pair of particles closer than r_i + r_j, by brute force (frozen pairs aside: they
// exert no force on each other and are never listed), with the pair phase's rule.
std::size_t touching_by_brute_force(const core::State& s) {
  const core::Particles& p = s.particles;
  const core::PeriodicSeparation separation(s.box);
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.frozen[i] && p.frozen[j]) continue;
      double d[3];
      const double rsq = separation(p.position[i], p.position[j], d);
      const double radsum = p.radius[i] + p.radius[j];
      n += !(rsq >= radsum * radsum);
    }
  return n;
}

}  // namespace

TEST_CASE("the inner list holds every touching pair through inner and outer rebuilds",
          "[core]") {
  core::Simulation sim(test::agitated_pile(), tilted(0.15));
  sim.evaluate_forces();
  const double first_skin = sim.stats().inner_skin;
  std::size_t checked = 0;
  for (int step = 1; step <= 400; ++step) {
    sim.advance(1);
    if (step % 4 != 0) continue;
    INFO("step " << step);
    REQUIRE(sim.stats().touching_pairs == touching_by_brute_force(sim.state()));
    ++checked;
  }
  CHECK(checked == 100);
  // both lists were rebuilt, the inner one more often, and its skin grew with the motion
  CHECK(sim.stats().neighbor_builds > 1);
  CHECK(sim.stats().inner_builds > sim.stats().neighbor_builds + 3);
  CHECK(sim.stats().inner_skin > first_skin);
}

TEST_CASE("the inner skin shrinks where the particles barely move", "[core]") {
  // A cubic lattice of touching-close spheres gliding as one, slowly: its inner list is
  // rebuilt about every thousand steps at first, then, thinner, more often.
  core::State s;
  s.box = core::Box{10.02, 10.02};
  const double r = 0.5, spacing = 1.002;
  std::uint64_t id = 1;
  for (int iz = 0; iz < 4; ++iz)
    for (int iy = 0; iy < 10; ++iy)
      for (int ix = 0; ix < 10; ++ix) {
        const core::Vec3 x(0.5 + ix * spacing, 0.5 + iy * spacing, 2.0 + iz * spacing);
        const std::size_t k = s.particles.add(id++, core::Species::fine, false, r,
                                              core::sphere_mass(r), x);
        s.particles.velocity[k] = core::Vec3(0.1, 0.0, 0.0);
      }
  core::SimulationParams p;
  p.gravity = core::Vec3::Zero();
  p.skin = 0.15;
  core::Simulation sim(s, p);
  sim.evaluate_forces();
  const double first_skin = sim.stats().inner_skin;
  sim.advance(6000);
  INFO("inner builds " << sim.stats().inner_builds << ", skin " << sim.stats().inner_skin);
  CHECK(sim.stats().neighbor_builds == 1);
  CHECK(sim.stats().inner_builds > 5);
  CHECK(sim.stats().inner_skin < 0.5 * first_skin);
  CHECK(sim.stats().touching_pairs == 0);
}

TEST_CASE("outer skins from thin to thick give the same digest", "[core][determinism]") {
  const core::State s = test::agitated_pile();
  auto digest = [&](double skin) {
    core::Simulation sim(s, tilted(skin));
    sim.evaluate_forces();
    sim.advance(300);
    return core::to_hex(core::state_digest(sim.state()));
  };
  const std::string reference = digest(0.15);
  // 0.02: the inner skin soon meets the outer one, and the outer list is rebuilt often
  CHECK(digest(0.02) == reference);
  CHECK(digest(0.6) == reference);
}
