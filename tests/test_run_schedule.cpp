// The run schedule: samples at the nominal times the manifest names, the last one at the
// end of the run, labelled with those times (issue 10, item 7).
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <vector>

#include "provenance/manifest/manifest.hpp"
#include "provenance/run/run_schedule.hpp"

using namespace chute;
using provenance::RunSchedule;
using provenance::SampleSeries;

namespace {

// Every step of the series from flow_start to end_step, walked the way the run loop does.
std::vector<std::uint64_t> walk(const SampleSeries& s) {
  std::vector<std::uint64_t> steps;
  if (s.on(s.flow_start_step)) steps.push_back(s.flow_start_step);
  for (std::uint64_t at = s.next_after(s.flow_start_step); at <= s.end_step; at = s.next_after(at))
    steps.push_back(at);
  return steps;
}

}  // namespace

TEST_CASE("nominal times read as the decimal numbers the manifest names", "[schedule]") {
  CHECK(provenance::nominal_time(3, 0.1) == 0.3);  // 3 * 0.1 is 0.30000000000000004
  CHECK(provenance::nominal_time(40, 5.0) == 200.0);
  // Two series meeting at one instant label it with the same bits.
  CHECK(provenance::nominal_time(3, 0.03) == provenance::nominal_time(1, 0.09));
  CHECK(provenance::nominal_time(0, 0.25) == 0.0);
}

TEST_CASE("the tiny preset's last profile sample is taken at the end of the run", "[schedule]") {
  const provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny.toml");
  const std::uint64_t start = 1234;
  const RunSchedule sch(m, start);
  // duration 1 at dt 1.5e-4: round(6666.67) = 6667 steps; every 0.25 -> five samples.
  REQUIRE(sch.end_step == start + 6667);
  const auto steps = walk(sch.profiles);
  REQUIRE(steps.size() == 5);
  CHECK(steps.back() == sch.end_step);
  CHECK(sch.last_profile_step() == sch.end_step);
  const std::vector<double> expected{0.0, 0.25, 0.5, 0.75, 1.0};
  for (std::size_t k = 0; k < steps.size(); ++k) {
    INFO("sample " << k << " at step " << steps[k]);
    CHECK(sch.profiles.time_at(steps[k]) == expected[k]);
    // Each step is the one nearest its nominal time.
    CHECK(std::abs(sch.flow_time(steps[k], m.run.dt) - expected[k]) <= 0.5 * m.run.dt);
  }
  // Checkpoints every 0.5: the second is the end step itself, not a step before it.
  CHECK(sch.is_checkpoint_step(start + 3333));
  CHECK_FALSE(sch.is_checkpoint_step(start + 6666));
  CHECK(sch.is_checkpoint_step(sch.end_step));
  // Nothing is sampled before the flow or after its end.
  CHECK_FALSE(sch.profiles.on(start - 1));
  constexpr auto kNone = std::numeric_limits<std::uint64_t>::max();
  for (const SampleSeries* series : {&sch.profiles, &sch.kinetic_energy, &sch.checkpoints})
    CHECK(series->next_after(sch.end_step) == kNone);
}

TEST_CASE("the demo's samples lie on its nominal times, the last at t = 200", "[schedule]") {
  const provenance::Manifest m = provenance::parse_manifest(
      "preset = \"demo\"\n[run]\nduration = 200.0\n[output]\nprofile_every = 5.0\n", "demo.toml");
  const RunSchedule sch(m, 0);
  const auto steps = walk(sch.profiles);
  REQUIRE(steps.size() == 41);
  CHECK(steps.back() == sch.end_step);
  CHECK(sch.profiles.time_at(steps[30]) == 150.0);
  CHECK(sch.profiles.time_at(steps.back()) == 200.0);
}

TEST_CASE("series events interleave and an interval below a step samples every step",
          "[schedule]") {
  // dt 0.3: samples every 1.0 fall on round(k / 0.3) = 0, 3, 7, 10, 13, 17, ...
  const SampleSeries s(1.0, 0.3, 100, 120);
  CHECK(walk(s) == std::vector<std::uint64_t>{100, 103, 107, 110, 113, 117, 120});
  CHECK(s.next_after(99) == 100);
  CHECK(s.next_after(120) == std::numeric_limits<std::uint64_t>::max());
  CHECK(s.last_step() == 120);
  CHECK(s.time_at(107) == 2.0);
  CHECK_FALSE(s.on(108));

  const SampleSeries fine(0.01, 0.3, 0, 5);
  CHECK(walk(fine) == std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5});
  CHECK(fine.time_at(4) == 1.2);

  const SampleSeries never(0.0, 0.3, 0, 5);
  CHECK_FALSE(never.on(0));
  CHECK(never.next_after(0) == std::numeric_limits<std::uint64_t>::max());
}
