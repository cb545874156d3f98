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

namespace {

// The agitated pile 40x hotter: speeds up to ~35 sqrt(g d), a dilute, fast flow in which a
// 0.15 d skin lasts a few dozen steps, as in the decisive campaign's alpha = 8 chute.
core::State hot_pile(double width = 20.0) {
  core::State s = test::agitated_pile(24.0, width);
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    if (!s.particles.frozen[k]) s.particles.velocity[k] *= 40.0;
  return s;
}

struct SkinRun {
  std::string digest;
  double outer_skin;
  std::uint64_t builds;
};

SkinRun run_hot(const core::State& s, bool adapt, int threads, double skin = 0.15) {
  omp_set_num_threads(threads);
  core::SimulationParams params = tilted(skin);
  params.adapt_skin = adapt;
  core::Simulation sim(s, params);
  sim.evaluate_forces();
  sim.advance(600);
  omp_set_num_threads(omp_get_num_procs());
  return {core::to_hex(core::state_digest(sim.state())), sim.stats().outer_skin,
          sim.stats().neighbor_builds};
}

}  // namespace

TEST_CASE("the adaptive outer skin grows in a fast flow and changes no bit", "[core][determinism]") {
  const core::State s = hot_pile();
  const SkinRun fixed = run_hot(s, false, 1);
  const SkinRun adapted = run_hot(s, true, 2);
  CHECK(fixed.outer_skin == 0.15);
  CHECK(adapted.outer_skin > 0.3);   // grown, by 1.4 per short-lived list...
  CHECK(adapted.outer_skin <= 0.5);  // ...to at most the periodic rule's margin
  CHECK(adapted.builds < fixed.builds);
  CHECK(adapted.digest == fixed.digest);
  CHECK(run_hot(s, true, 1).digest == fixed.digest);
  CHECK(run_hot(s, false, 2, 0.5).digest == fixed.digest);
}

TEST_CASE("the adaptive outer skin stays within what the box admits", "[core][determinism]") {
  // 10 d wide, below the periodic side rule for these radii (2 (2 r_max + 0.5) = 10.9 d;
  // the engine alone does not refuse it): no room to grow, the skin stays at 0.15
  const core::State s = hot_pile(10.0);
  const SkinRun adapted = run_hot(s, true, 2);
  CHECK(adapted.outer_skin == 0.15);
  CHECK(adapted.digest == run_hot(s, false, 1).digest);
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
