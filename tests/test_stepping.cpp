// The one stepping loop (experiments/stepping.hpp): it stops at every due step, never
// advances more than a chunk at once, honours a stop request before each advance, and
// splitting the advance leaves the trajectory's bits as they are.
#include <catch2/catch.hpp>

#include <vector>

#include "core/digest.hpp"
#include "experiments/stepping.hpp"
#include "support/two_body.hpp"

using namespace chute;
using experiments::SteppingPlan;

namespace {

core::Simulation falling_pair() {
  core::State s = test::empty_state();
  s.particles.add(0, core::Species::fine, false, 0.5, 1.0, {10.0, 10.0, 10.0});
  s.particles.add(1, core::Species::fine, false, 0.5, 1.0, {10.2, 10.0, 11.05});
  core::SimulationParams p = test::no_gravity();
  p.gravity = core::Vec3(0.3, 0.0, -1.0);
  return core::Simulation(s, p);
}

}  // namespace

TEST_CASE("the stepping loop stops at every due step and at most a chunk apart",
          "[stepping]") {
  core::Simulation sim = falling_pair();
  std::vector<std::pair<std::uint64_t, std::uint64_t>> advances;
  SteppingPlan plan;
  plan.end = 1730;
  plan.next_due = [](std::uint64_t now) { return now < 120 ? 120 : now < 1300 ? 1300 : 5000; };
  plan.at_step = [&](std::uint64_t from, std::uint64_t to) { advances.emplace_back(from, to); };
  CHECK(experiments::step_through(sim, plan) == 1730);
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> expected{
      {0, 120}, {120, 620}, {620, 1120}, {1120, 1300}, {1300, 1730}};
  CHECK(advances == expected);

  // The same steps in one piece give the same bits.
  core::Simulation whole = falling_pair();
  whole.advance(1730);
  CHECK(core::state_digest(whole.state()) == core::state_digest(sim.state()));
}

TEST_CASE("the stepping loop ends early on a stop request, and never stalls",
          "[stepping]") {
  core::Simulation sim = falling_pair();
  int advances = 0;
  SteppingPlan plan;
  plan.end = 10000;
  plan.next_due = [](std::uint64_t now) { return now; };  // a due step not after now
  plan.at_step = [&](std::uint64_t from, std::uint64_t to) {
    CHECK(to == from + 1);  // taken as "the next step", not as "no advance"
    ++advances;
  };
  plan.stop = [&] { return advances == 7; };
  CHECK(experiments::step_through(sim, plan) == 7);
  CHECK(sim.step_count() == 7);
}

TEST_CASE("a timed stepping plan starts small and grows its advances to the wall time asked, "
          "within its cap and the due steps",
          "[stepping]") {
  core::Simulation sim = falling_pair();
  std::vector<std::pair<std::uint64_t, std::uint64_t>> advances;
  SteppingPlan plan;
  plan.end = 3000;
  plan.next_due = [](std::uint64_t now) { return now < 1500 ? 1500 : 3000; };
  plan.chunk_seconds = 100.0;  // far more than any of these advances takes: the cap decides
  plan.max_chunk = 1000;
  plan.first_chunk = 64;
  plan.at_step = [&](std::uint64_t from, std::uint64_t to) { advances.emplace_back(from, to); };
  CHECK(experiments::step_through(sim, plan) == 3000);
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> expected{
      {0, 64}, {64, 1064}, {1064, 1500}, {1500, 2500}, {2500, 3000}};
  CHECK(advances == expected);
  core::Simulation whole = falling_pair();
  whole.advance(3000);
  CHECK(core::state_digest(whole.state()) == core::state_digest(sim.state()));
}
