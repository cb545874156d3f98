// The recorders of the run pipeline (provenance/run/recorders.hpp): what each is due at, what
// it keeps, and that a set of them is asked in order with one state per step.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/digest.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/run/recorders.hpp"
#include "support/profile_bits.hpp"
#include "support/storage_fixtures.hpp"
#include "support/two_body.hpp"

using namespace chute;
using namespace chute::provenance;

namespace {

core::State two_spheres(std::uint64_t step) {
  core::State s = test::empty_state();
  s.step = step;
  s.particles.add(0, core::Species::fine, false, 0.5, 1.0, {10.0, 10.0, 1.0});
  s.particles.add(1, core::Species::coarse, false, 1.0, 8.0, {12.0, 10.0, 3.0});
  s.particles.velocity[0] = core::Vec3(1.0, 0.0, 0.0);
  return s;
}

// Collects what a ProfileRecorder hands over.
struct CollectingSink : SampleSink {
  experiments::ProfileGrid g = experiments::profile_grid(experiments::GridSpec{4.0, 2.0, 0.5, 1.0});
  std::vector<experiments::TimedProfile> profiles;
  std::vector<experiments::KineticEnergySample> energies;
  const experiments::ProfileGrid& grid() const override { return g; }
  void append_profile(const experiments::TimedProfile& s) override { profiles.push_back(s); }
  void append_kinetic_energy(const experiments::KineticEnergySample& s) override {
    energies.push_back(s);
  }
};

// A recorder that notes the steps it was given, into a log shared with others.
struct Noting : Recorder {
  std::string name;
  std::vector<std::uint64_t> at;
  std::vector<std::string>* log;
  Noting(std::string n, std::vector<std::uint64_t> steps, std::vector<std::string>* l)
      : name(std::move(n)), at(std::move(steps)), log(l) {}
  std::uint64_t next_due(std::uint64_t now) const override {
    for (auto s : at)
      if (s > now) return s;
    return kNeverDue;
  }
  bool due(std::uint64_t step) const override {
    return std::find(at.begin(), at.end(), step) != at.end();
  }
  void record(std::uint64_t step, const StepSample& at) override {
    log->push_back(name + "@" + std::to_string(step) + " state " + std::to_string(at.state().step));
  }
};

}  // namespace

TEST_CASE("a profile recorder samples each series at its own steps with its nominal times",
          "[recorders]") {
  // Flow from step 100, dt 0.1: profiles every 1.0 (10 steps), energy every 0.5 (5 steps).
  const SampleSeries profiles(1.0, 0.1, 100, 130), energy(0.5, 0.1, 100, 130);
  experiments::SegregationNormalizer normalizer;
  CollectingSink sink;
  ProfileRecorder r(profiles, energy, normalizer, sink, experiments::Summation::id_order);
  CHECK(r.next_due(100) == 105);
  CHECK(r.next_due(105) == 110);
  CHECK(r.next_due(130) == kNeverDue);
  CHECK(r.due(100));
  CHECK(r.due(105));
  CHECK_FALSE(r.due(107));
  for (std::uint64_t s : {100u, 105u, 110u}) r.record(s, two_spheres(s));
  REQUIRE(sink.profiles.size() == 2);
  REQUIRE(sink.energies.size() == 3);
  CHECK(sink.profiles[1].step == 110);
  CHECK(sink.profiles[1].time == 1.0);
  CHECK(sink.energies[1].time == 0.5);
  // 0.5 m v^2 of the one moving sphere, mass 1 and speed 1.
  CHECK(sink.energies[0].translational == 0.5);
}

TEST_CASE("a snapshot recorder writes one file per series step into its folder", "[recorders]") {
  test::ScratchDir dir;
  storage::SnapshotOptions options;
  SnapshotRecorder r(SampleSeries(2.0, 1.0, 0, 10), dir.path() / "snaps", options);
  CHECK(r.next_due(0) == 2);
  CHECK_FALSE(r.due(3));
  r.record(2, two_spheres(2));
  r.record(4, two_spheres(4));
  CHECK(r.written() == 2);
  CHECK(std::filesystem::is_regular_file(dir.path() / "snaps" /
                                         storage::snapshot_file_name(4, options)));
}

TEST_CASE("a digest recorder reports the state digest at its steps, skipping those asked",
          "[recorders]") {
  std::vector<std::pair<std::uint64_t, std::string>> reported;
  DigestRecorder r(
      {30, 10, 20, 10},
      [&](std::uint64_t step, const std::string& d) { reported.emplace_back(step, d); },
      [](std::uint64_t step) { return step == 20; });
  CHECK(r.next_due(0) == 10);
  CHECK(r.next_due(10) == 20);
  CHECK(r.next_due(30) == kNeverDue);
  CHECK(r.due(10));
  CHECK_FALSE(r.due(20));  // skipped: a checkpoint reports it
  CHECK_FALSE(r.due(15));
  const core::State s = two_spheres(10);
  r.record(10, s);
  REQUIRE(reported.size() == 1);
  CHECK(reported[0].second == core::to_hex(core::state_digest(s)));
}

TEST_CASE("a set of recorders is due at the earliest of them and asks each in order",
          "[recorders]") {
  std::vector<std::string> log;
  Noting a("a", {5, 9}, &log), b("b", {5, 7}, &log);
  Recorders set;
  set.add(a);
  set.add(b);
  CHECK(set.next_due(0) == 5);
  CHECK(set.next_due(5) == 7);
  CHECK(set.next_due(9) == kNeverDue);
  CHECK_FALSE(set.due(6));
  set.record(5, two_spheres(5));
  set.record(6, two_spheres(6));  // nobody is due: nothing happens
  set.record(7, two_spheres(7));
  CHECK(log == std::vector<std::string>{"a@5 state 5", "b@5 state 5", "b@7 state 7"});
}

TEST_CASE("an exact-sum profile recorder samples the engine without taking its state",
          "[recorders]") {
  // output.summation = "exact": the sample comes from the engine's per-rank sums, the same
  // bits as from the state, and no state is taken for it (a gather over ranks).
  const SampleSeries every_step(0.1, 0.1, 0, 10);
  const core::State start = two_spheres(0);
  core::Simulation sim(start, core::SimulationParams{});
  experiments::SegregationNormalizer from_engine, from_state;
  CollectingSink engine_sink, state_sink;
  ProfileRecorder engine(every_step, every_step, from_engine, engine_sink,
                         experiments::Summation::exact);
  ProfileRecorder state(every_step, every_step, from_state, state_sink,
                        experiments::Summation::exact);
  const StepSample at(sim);
  engine.record(0, at);
  CHECK_FALSE(at.state_taken());
  state.record(0, start);
  REQUIRE(engine_sink.profiles.size() == 1);
  REQUIRE(state_sink.profiles.size() == 1);
  CHECK(test::same_profile_bits(engine_sink.profiles[0].profile, state_sink.profiles[0].profile));
  CHECK(test::same_bits_or_nan(engine_sink.profiles[0].segregation.com_coarse,
                               state_sink.profiles[0].segregation.com_coarse));
  CHECK(engine_sink.energies[0].translational == 0.5);
  CHECK(state_sink.energies[0].translational == 0.5);
}
