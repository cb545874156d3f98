// Bitwise determinism: thread count, memory order and neighbor-rebuild timing never change
// the digest; a state taken mid-run and restored continues to the same bits.
#include <omp.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "core/digest.hpp"
#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

core::SimulationParams tilted(double skin = 0.15) {
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(22.0);
  p.wall_z = 0.0;
  p.skin = skin;
  return p;
}

std::string run_digest(const core::State& s, int threads, int steps, double skin = 0.15) {
  omp_set_num_threads(threads);
  core::Simulation sim(s, tilted(skin));
  sim.evaluate_forces();
  sim.advance(steps);
  omp_set_num_threads(omp_get_num_procs());
  return core::to_hex(core::state_digest(sim.state()));
}

}  // namespace

TEST_CASE("digests are identical for 1, 2 and 3 threads", "[core][determinism]") {
  const core::State s = test::agitated_pile();
  REQUIRE(s.particles.size() > 2000);
  const std::string d1 = run_digest(s, 1, 300);
  CHECK(run_digest(s, 2, 300) == d1);
  CHECK(run_digest(s, 3, 300) == d1);
}

TEST_CASE("contacts open and close in the determinism pile", "[core][determinism]") {
  core::Simulation sim(test::agitated_pile(), tilted());
  sim.evaluate_forces();
  const auto before = sim.state().pair_history;
  sim.advance(300);
  const auto after = sim.state().pair_history;
  auto key = [](const core::PairHistory& h) { return std::make_pair(h.id_a, h.id_b); };
  std::set<std::pair<std::uint64_t, std::uint64_t>> a, b;
  for (const auto& h : before) a.insert(key(h));
  for (const auto& h : after) b.insert(key(h));
  std::size_t opened = 0, closed = 0;
  for (const auto& k : a) closed += b.count(k) == 0;
  for (const auto& k : b) opened += a.count(k) == 0;
  CHECK(a.size() > 200);
  CHECK(closed > 50);
  CHECK(opened > 50);
  CHECK(sim.stats().neighbor_builds > 1);
}

TEST_CASE("re-sorting particles in memory and changing the skin leave the digest unchanged",
          "[core][determinism]") {
  const core::State s = test::agitated_pile();
  const std::string reference = run_digest(s, 2, 300);
  core::State shuffled = s;
  std::vector<std::size_t> order(s.particles.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = order.size() - 1 - k;
  shuffled.particles.permute(order);
  CHECK(run_digest(shuffled, 2, 300) == reference);
  // a different skin rebuilds the neighbor list at different steps
  CHECK(run_digest(s, 2, 300, 0.05) == reference);
  CHECK(run_digest(s, 2, 300, 0.4) == reference);
}

TEST_CASE("a restored mid-run state continues bit for bit", "[core][determinism]") {
  const core::State s = test::agitated_pile();
  core::Simulation straight(s, tilted());
  straight.evaluate_forces();
  straight.advance(300);
  core::Simulation first(s, tilted());
  first.evaluate_forces();
  first.advance(150);
  core::Simulation second(first.state(), tilted());  // no force re-evaluation
  second.advance(150);
  CHECK(core::state_digest(second.state()) == core::state_digest(straight.state()));
}
