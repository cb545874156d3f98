// Same bits on every rank count: the domain-decomposed engine over the ranks this binary
// was started with (mpirun -np P) gives, step for step, the digest of the single-process
// engine, for one and two threads, on an agitated alpha = 4 and alpha = 8 pile whose
// particles cross the rank boundaries and the periodic faces and whose contacts open and
// close across them. Run by CTest for P = 1, 2, 3, 4 (tests/CMakeLists.txt).
#include <omp.h>
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/digest.hpp"
#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

core::SimulationParams tilted() {
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(22.0);
  p.wall_z = 0.0;
  return p;
}

// An alpha = 8 pile just wide enough for 3 ranks in x and 2 x 2 (sub-domains of at least
// one coarse contact range + skin, 8.84 here), agitated like support/agitated_pile.hpp; the coarse
// particles keep their size so that the ghost width stays small.
core::State alpha8_pile() {
  experiments::PileSpec spec;
  spec.alpha = 8.0;
  spec.coarse_mass_fraction = 0.5;
  spec.length = 27.0;
  spec.width = 18.0;
  spec.resting_height = 9.0;
  spec.seed = 5;
  core::State s = experiments::build_pile(spec).state;
  auto& p = s.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    if (p.species[k] == core::Species::fine) {
      p.radius[k] *= 1.12;
      p.mass[k] = core::sphere_mass(p.radius[k]);
    }
    for (int c = 0; c < 3; ++c) {
      p.velocity[k][c] = core::uniform(-0.8, 0.8, 7, p.id[k], core::Purpose::test, c);
      p.angular_velocity[k][c] = core::uniform(-2, 2, 7, p.id[k], core::Purpose::test, 3 + c);
    }
  }
  return s;
}

// The pile sliding diagonally over its base, shifted periodically so that its first mobile
// particle sits just short of the periodic faces: within a few hundred steps particles
// cross the faces and the cuts between ranks (and rebuilds come often).
core::State drifting(core::State s) {
  auto& p = s.particles;
  std::size_t first = 0;
  while (p.frozen[first]) ++first;
  const double ox = s.box.lx - p.position[first].x() - 0.02;
  const double oy = s.box.ly - p.position[first].y() - 0.02;
  for (std::size_t k = 0; k < p.size(); ++k) {
    double x = p.position[k].x() + ox, y = p.position[k].y() + oy;
    if (x >= s.box.lx) x -= s.box.lx;
    if (y >= s.box.ly) y -= s.box.ly;
    p.position[k].x() = x;
    p.position[k].y() = y;
    if (!p.frozen[k]) p.velocity[k] += core::Vec3(6.0, 4.0, 0.0);
  }
  return s;
}

struct Trace {
  std::vector<std::string> digests;  // after evaluate_forces, then every `every` steps
  std::vector<double> energies;
  core::SimulationStats stats;
};

Trace trace(const core::State& s, std::shared_ptr<core::Comm> comm, int threads, int steps,
            int every) {
  omp_set_num_threads(threads);
  core::Simulation sim(s, tilted(), std::move(comm));
  sim.evaluate_forces();
  Trace t;
  t.digests.push_back(core::to_hex(core::state_digest(sim.state())));
  t.energies.push_back(sim.kinetic_energy());
  for (int k = 0; k < steps; k += every) {
    sim.advance(every);
    t.digests.push_back(core::to_hex(core::state_digest(sim.state())));
    t.energies.push_back(sim.kinetic_energy());
  }
  t.stats = sim.stats();
  return t;
}

// Unwrapped crossings of the periodic faces between two states.
void check_crossings(const core::State& pile, int steps) {
  core::Simulation probe(pile, tilted(), core::serial_comm());
  probe.evaluate_forces();
  probe.advance(steps);
  const core::State end = probe.state();
  std::size_t in_x = 0, in_y = 0;
  for (std::size_t k = 0; k < pile.particles.size(); ++k) {
    in_x += pile.particles.image_x[k] != end.particles.image_x[k];
    in_y += pile.particles.image_y[k] != end.particles.image_y[k];
  }
  CHECK(in_x > 0);
  CHECK(in_y > 0);
}

void check_pile(const core::State& pile, int steps, int every) {
  const int ranks = core::world_comm()->size();
  check_crossings(pile, steps);
  const Trace reference = trace(pile, core::serial_comm(), 1, steps, every);
  for (int threads : {1, 2}) {
    INFO("ranks " << ranks << " threads " << threads);
    const Trace t = trace(pile, core::world_comm(), threads, steps, every);
    REQUIRE(t.digests.size() == reference.digests.size());
    for (std::size_t k = 0; k < t.digests.size(); ++k) {
      INFO("step " << k * every);
      CHECK(t.digests[k] == reference.digests[k]);
      CHECK(t.energies[k] == reference.energies[k]);  // exact: summed in id order
    }
    if (ranks > 1) {
      CHECK(t.stats.neighbor_builds > 1);
      CHECK(t.stats.migrated > 0);              // particles changed owner
      CHECK(t.stats.ghosts > 0);
      CHECK(t.stats.split_touching_pairs > 0);  // contacts across a rank boundary
    }
  }
}

}  // namespace

TEST_CASE("alpha 4 pile: the same digests on every rank count and thread count", "[mpi]") {
  check_pile(drifting(test::agitated_pile()), 300, 100);
}

TEST_CASE("alpha 8 pile: the same digests on every rank count and thread count", "[mpi]") {
  const core::State pile = drifting(alpha8_pile());
  REQUIRE(pile.particles.size() > 1000);
  check_pile(pile, 200, 100);
}

TEST_CASE("a state taken at one rank count continues at another to the same bits", "[mpi]") {
  const core::State pile = drifting(test::agitated_pile());
  const Trace reference = trace(pile, core::serial_comm(), 1, 200, 200);
  // P ranks for the first half, one for the second
  core::State half;
  {
    core::Simulation sim(pile, tilted(), core::world_comm());
    sim.evaluate_forces();
    sim.advance(100);
    half = sim.state();
  }
  {
    core::Simulation sim(half, tilted(), core::serial_comm());
    sim.advance(100);
    CHECK(core::to_hex(core::state_digest(sim.state())) == reference.digests.back());
  }
  // one rank for the first half, P for the second
  {
    core::Simulation sim(pile, tilted(), core::serial_comm());
    sim.evaluate_forces();
    sim.advance(100);
    half = sim.state();
  }
  core::Simulation sim(half, tilted(), core::world_comm());
  sim.advance(100);
  CHECK(core::to_hex(core::state_digest(sim.state())) == reference.digests.back());
}

TEST_CASE("a box too small for the ranks is refused with the minimum size", "[mpi]") {
  const int ranks = core::world_comm()->size();
  core::State s = test::agitated_pile();  // ghost width 2 * 2.24 + 0.15 = 4.63
  if (ranks == 1) {
    CHECK_NOTHROW(core::Simulation(s, tilted(), core::world_comm()));
    return;
  }
  core::SimulationParams p = tilted();
  p.skin = 30.0;  // a ghost width larger than the box
  try {
    core::Simulation sim(s, p, core::world_comm());
    FAIL("a box too small for the ranks was accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("too small for " + std::to_string(ranks) + " ranks") !=
          std::string::npos);
    CHECK(std::string(e.what()).find("at least") != std::string::npos);
  }
  // the followers dropped the call and still follow: a proper engine works afterwards
  core::Simulation ok(s, tilted(), core::world_comm());
  ok.evaluate_forces();
  ok.advance(5);
  CHECK(ok.step_count() == 5);
}
