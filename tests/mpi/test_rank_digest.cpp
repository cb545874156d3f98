// Same bits on every rank count: the domain-decomposed engine over the ranks this binary
// was started with (mpirun -np P) gives, step for step, the digest of the single-process
// engine, for one and two threads, on an agitated alpha = 4 and alpha = 8 pile whose
// particles cross the rank boundaries and the periodic faces and whose contacts open and
// close across them. Run by CTest for P = 1, 2, 3, 4, 6, 9 (3 x 3) and 16 (4 x 4)
// (tests/CMakeLists.txt).
#include <omp.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <utility>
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

// The grid of px x py sub-domains (px >= py) closest to square for `ranks`, which is the
// one the decomposition picks when the box is at least as long as it is wide and fits.
std::pair<int, int> square_grid(int ranks) {
  int py = 1;
  for (int f = 1; f * f <= ranks; ++f)
    if (ranks % f == 0) py = f;
  return {ranks / py, py};
}

// An alpha = 8 pile just wide enough for the ranks' grid: 27 x 18 for 3 ranks in x, 2 x 2
// and 3 x 2 (sub-domains of at least one coarse contact range + skin, 8.84 here), 9 per
// sub-domain beyond (27 x 27 for 3 x 3, 36 x 36 for 4 x 4); agitated like
// support/agitated_pile.hpp. The coarse particles keep their size so that the ghost width
// stays small.
core::State alpha8_pile(int ranks) {
  const auto [px, py] = square_grid(ranks);
  experiments::PileSpec spec;
  spec.alpha = 8.0;
  spec.coarse_mass_fraction = 0.5;
  spec.length = std::max(27.0, 9.0 * px);
  spec.width = std::max(18.0, 9.0 * py);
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
  // the communicator's totals over the steps, and the outer rebuilds among them
  core::Simulation::RankTotals before, after;
  std::uint64_t rebuilds = 0;
  int steps = 0;
};

Trace trace(const core::State& s, std::shared_ptr<core::Comm> comm, int threads, int steps,
            int every) {
  omp_set_num_threads(threads);
  core::Simulation sim(s, tilted(), std::move(comm));
  sim.evaluate_forces();
  Trace t;
  t.digests.push_back(core::to_hex(core::state_digest(sim.state())));
  t.energies.push_back(sim.kinetic_energy());
  t.before = sim.rank_totals();
  const std::uint64_t builds = sim.stats().neighbor_builds;
  for (int k = 0; k < steps; k += every) {
    sim.advance(every);
    t.digests.push_back(core::to_hex(core::state_digest(sim.state())));
    t.energies.push_back(sim.kinetic_energy());
    t.steps += every;
  }
  t.after = sim.rank_totals();
  t.stats = sim.stats();
  t.rebuilds = t.stats.neighbor_builds - builds;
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

// The exchanges go to the neighbouring sub-domains only: a step's ghost update is one
// message to each (a rebuild two: migrants, then ghosts), unless a migrant had to skip a
// rank, when that rebuild's migration is one all-to-all. In these piles' grids every rank
// has as many neighbours as the leader: 1 (2 x 1), 2 (3 x 1), 3 (2 x 2), 5 (3 x 2), and
// 8 from 3 x 3 on, whatever the rank count.
void check_messages(const Trace& t, int ranks) {
  const std::uint64_t nb = t.stats.neighbour_ranks, p = static_cast<std::uint64_t>(ranks);
  CHECK(nb >= 1);
  CHECK(nb <= 8);
  if (ranks >= 9) CHECK(nb == 8);
  const std::uint64_t messages = t.after.messages - t.before.messages;
  const std::uint64_t all_to_all = t.after.all_to_all - t.before.all_to_all;  // summed over ranks
  REQUIRE(all_to_all % p == 0);
  const std::uint64_t fallbacks = all_to_all / p;
  INFO("steps " << t.steps << " rebuilds " << t.rebuilds << " all-to-all migrations "
                << fallbacks << " neighbours " << nb);
  CHECK(messages ==
        p * (nb * (t.steps + t.rebuilds - fallbacks) + 2 * (p - 1) * fallbacks));
  CHECK(t.after.exchange_bytes > t.before.exchange_bytes);
  CHECK(t.after.max_messages >= t.after.messages / p);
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
      // most steps' ghost updates travelled while the interior pairs were evaluated
      CHECK(t.stats.overlapped_updates > static_cast<std::uint64_t>(t.steps) / 2);
      CHECK(t.stats.interior_pairs > 0);
      CHECK(t.stats.interior_pairs < t.stats.candidate_pairs);
      check_messages(t, ranks);
    }
  }
}

}  // namespace

// The alpha = 4 pile sized for the ranks' grid: the shared 24 x 20 one up to 3 x 3, 24 x 24
// for 4 x 4 (sub-domains of at least its ghost width, 5.0).
core::State alpha4_pile(int ranks) {
  return square_grid(ranks).second >= 4 ? test::agitated_pile(24.0, 24.0) : test::agitated_pile();
}

TEST_CASE("alpha 4 pile: the same digests on every rank count and thread count", "[mpi]") {
  check_pile(drifting(alpha4_pile(core::world_comm()->size())), 300, 100);
}

TEST_CASE("alpha 8 pile: the same digests on every rank count and thread count", "[mpi]") {
  const core::State pile = drifting(alpha8_pile(core::world_comm()->size()));
  REQUIRE(pile.particles.size() > 1000);
  check_pile(pile, 200, 100);
}

TEST_CASE("a state taken at one rank count continues at another to the same bits", "[mpi]") {
  const core::State pile = drifting(alpha4_pile(core::world_comm()->size()));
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
  core::State s = alpha4_pile(ranks);  // ghost width 2 * 2.43 + 0.15 = 5.01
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

// A long thin pile (90 d x 6 d: one row of sub-domains, each at least the ghost width, 5.0)
// whose particles beyond its first third are frozen where they are: frozen ones cost little,
// so the first rebuild moves the cuts from equal widths into that third, and particles of
// the middle sub-domains find their new owners several ranks away. From 5 ranks on (a row
// of 5 or more, where a rank has non-neighbours) that migration must fall back to one
// all-to-all; the bits are those of one process either way.
TEST_CASE("a migration past the neighbours falls back to an all-to-all, same bits", "[mpi]") {
  const int ranks = core::world_comm()->size();
  experiments::PileSpec spec;
  spec.alpha = 4.0;
  spec.coarse_mass_fraction = 0.5;
  spec.length = 90.0;
  spec.width = 6.0;
  spec.resting_height = 4.0;
  spec.seed = 13;
  core::State s = experiments::build_pile(spec).state;
  auto& p = s.particles;
  std::size_t mobile = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    if (p.position[k].x() >= 30.0) {
      p.frozen[k] = 1;
      p.velocity[k] = core::Vec3::Zero();
      p.angular_velocity[k] = core::Vec3::Zero();
      continue;
    }
    ++mobile;
    for (int c = 0; c < 3; ++c)
      p.velocity[k][c] = core::uniform(-0.5, 0.5, 9, p.id[k], core::Purpose::test, c);
  }
  REQUIRE(mobile > 100);
  const Trace reference = trace(s, core::serial_comm(), 1, 100, 50);
  const std::uint64_t before = core::world_comm()->counters().all_to_all;
  const Trace t = trace(s, core::world_comm(), 2, 100, 50);
  // every rank takes the fallback alike: the leader's own count tells
  const std::uint64_t fallbacks = core::world_comm()->counters().all_to_all - before;
  INFO("ranks " << ranks << " all-to-all migrations " << fallbacks);
  REQUIRE(t.digests.size() == reference.digests.size());
  for (std::size_t k = 0; k < t.digests.size(); ++k) {
    CHECK(t.digests[k] == reference.digests[k]);
    CHECK(t.energies[k] == reference.energies[k]);
  }
  if (ranks >= 5) CHECK(fallbacks >= 1);
  if (ranks < 3) CHECK(fallbacks == 0);  // every other rank is a neighbour
}

// The run driver's state check between chunks, made where the particles are (no state
// gathered): the same particle and text as the check of the gathered state, the smallest
// id winning over ranks; none on a sound pile. The particle count needs no gather either.
TEST_CASE("the state check over ranks names the particle the gathered state's check names",
          "[mpi]") {
  const int ranks = core::world_comm()->size();
  core::State s = drifting(alpha4_pile(ranks));
  const core::SimulationParams params = tilted();
  {
    core::Simulation sound(s, params, core::world_comm());
    CHECK(sound.particle_count() == s.particles.size());
    CHECK_FALSE(sound.first_unsound_particle().has_value());
  }
  // two runaway particles far apart (different ranks from 2 on), the later id first in x
  auto& p = s.particles;
  std::size_t low = p.size(), high = p.size();
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    if (p.position[k].x() < 0.25 * s.box.lx && (high == p.size() || p.id[k] > p.id[high])) high = k;
    if (p.position[k].x() > 0.5 * s.box.lx && (low == p.size() || p.id[k] < p.id[low])) low = k;
  }
  REQUIRE(low < p.size());
  REQUIRE(high < p.size());
  p.velocity[high] = core::Vec3(1e5, 0, 0);
  p.velocity[low] = core::Vec3(0, 2e5, 0);
  const auto expected = core::first_unsound_particle(p, params.dt, params.wall_z);
  REQUIRE(expected.has_value());
  core::Simulation sim(s, params, core::world_comm());
  const auto got = sim.first_unsound_particle();
  REQUIRE(got.has_value());
  CHECK(got->id == expected->id);
  CHECK(got->what == expected->what);
  CHECK(got->id == std::min(p.id[low], p.id[high]));
}
