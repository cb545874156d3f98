// A run's recent pace from its log (provenance/run/run_pace.hpp), on hand-made logs.
#include "provenance/run/run_pace.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace chute;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

storage::Event at(std::int64_t seconds, storage::EventBody body) {
  storage::Event e;
  e.wall_time_ns = seconds * kSecond;
  e.body = std::move(body);
  return e;
}

storage::Advanced advanced(std::uint64_t from, std::uint64_t to) {
  storage::Advanced a;
  a.from_step = from;
  a.to_step = to;
  return a;
}

storage::Checkpointed checkpointed(std::uint64_t step) {
  storage::Checkpointed c;
  c.step = step;
  return c;
}

}  // namespace

TEST_CASE("run pace: steps per second of the last segments, their median", "[run_pace]") {
  std::vector<storage::Event> log = {at(0, storage::RunCreated{})};
  // Segments of 1000 steps in 2, 4, 2 s, each followed by its checkpoint 0 s later.
  std::int64_t t = 0;
  std::uint64_t step = 0;
  for (std::int64_t seconds : {2, 4, 2}) {
    t += seconds;
    log.push_back(at(t, advanced(step, step + 1000)));
    log.push_back(at(t, checkpointed(step + 1000)));
    step += 1000;
  }
  // 500, 250, 500 steps/s: the median is 500
  REQUIRE(provenance::recent_steps_per_second(log) == 500.0);
  // The last one alone, and the last two (250 and 500: their mean)
  REQUIRE(provenance::recent_steps_per_second(log, 1) == 500.0);
  REQUIRE(provenance::recent_steps_per_second(log, 2) == 375.0);
}

TEST_CASE("run pace: a segment across a pause does not set the pace", "[run_pace]") {
  // 1000 steps/s for three segments, then a stop, a day's pause, and a resumed segment: its
  // wall time holds the pause. The median of the last five is still 1000.
  std::vector<storage::Event> log = {at(0, storage::RunCreated{})};
  std::int64_t t = 0;
  for (std::uint64_t k = 0; k < 3; ++k) {
    t += 1;
    log.push_back(at(t, advanced(1000 * k, 1000 * (k + 1))));
    log.push_back(at(t, checkpointed(1000 * (k + 1))));
  }
  t += 86400 + 1;
  log.push_back(at(t, advanced(3000, 4000)));
  REQUIRE(provenance::recent_steps_per_second(log) == 1000.0);
}

TEST_CASE("run pace: no segment, no pace", "[run_pace]") {
  REQUIRE(std::isnan(provenance::recent_steps_per_second({})));
  REQUIRE(std::isnan(provenance::recent_steps_per_second({at(0, storage::RunCreated{})})));
  // A segment appended within the same nanosecond as the record before it says nothing.
  REQUIRE(std::isnan(
      provenance::recent_steps_per_second({at(5, checkpointed(0)), at(5, advanced(0, 100))})));
}
