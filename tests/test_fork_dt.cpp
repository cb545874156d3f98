// End-to-end: a fork to a smaller run.dt (issue 26: the stiffness check forks a flowing
// state to the paper's k_n and dt). The child counts its steps in its own dt from the
// parent's flow start, so its flow time continues the parent's: its samples, kinetic
// energy and duration are in flow time, its steps increase through the fork, and it
// reproduces and resumes bit for bit like any run.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "provenance/manifest/canonical.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// wf_flow.toml: dt 1.5e-4, flow start after 6667 settling steps, checkpoints every 600 steps
// (0.09), profiles every 0.09, kinetic energy every 0.03, 0.6 of flow.
constexpr double kChildDt = 5e-5;  // a third

std::vector<std::string> dt_fork(const Parent& p, const fs::path& store) {
  return {"fork", p.id + "@" + std::to_string(p.status.checkpoints[1].step), "--set",
          "run.dt=5e-5", "--set", "contact.k_n=2e5", "--store", store.string()};
}

}  // namespace

TEST_CASE("fork to a smaller dt: the child's clock continues the parent's flow time",
          "[workflows][fork]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store = dir.path() / "store";
  copy_store(p.store, store);
  const auto r = chute_ok(dt_fork(p, store));
  const std::string child = word_after(r, "run");
  const storage::RunStore s(store);
  const storage::RunStatus st = s.status(child);
  REQUIRE(st.finished);

  const std::uint64_t flow_start = *p.status.flow_start_step;
  const std::uint64_t fork_step = p.status.checkpoints[1].step;
  const double t_fork = static_cast<double>(fork_step - flow_start) * 1.5e-4;
  const std::uint64_t start = flow_start + static_cast<std::uint64_t>(std::llround(t_fork / kChildDt));
  // Recorded in the child's canonical manifest.
  const auto record = provenance::parse_canonical(st.manifest, "child");
  REQUIRE(record.fork->start_step == start);
  REQUIRE_THAT(st.manifest, Contains("start_step = " + std::to_string(start)));
  // Its log: the parent's checkpoint at the fork step, then the same state renumbered.
  REQUIRE(st.checkpoints[0].step == fork_step);
  REQUIRE(st.checkpoints[0].address == p.status.checkpoints[1].address);
  REQUIRE(st.checkpoints[1].step == start);
  // It ends at 0.6 of flow in its own steps.
  REQUIRE(st.finished_at->step == flow_start + static_cast<std::uint64_t>(std::llround(0.6 / kChildDt)));

  // Its profiles: the parent's samples up to the fork, then the child's, on one clock.
  const auto data = storage::read_profiles(s.profiles_path(child));
  std::vector<double> times;
  for (std::size_t i = 0; i < data.profiles.size(); ++i) {
    const auto& tp = data.profiles[i];
    times.push_back(tp.time);
    if (i > 0) REQUIRE(tp.step > data.profiles[i - 1].step);
    // Every sample's step is its time in its own run's dt.
    const double dt = tp.step <= fork_step ? 1.5e-4 : kChildDt;
    REQUIRE(std::abs(static_cast<double>(tp.step - flow_start) * dt - tp.time) < 0.5 * dt);
  }
  REQUIRE(times == std::vector<double>{0.0, 0.09, 0.18, 0.27, 0.36, 0.45, 0.54});
  for (std::size_t i = 1; i < data.kinetic_energy.size(); ++i)
    REQUIRE(std::abs(data.kinetic_energy[i].time - data.kinetic_energy[i - 1].time - 0.03) < 1e-9);

  // It replays from its own checkpoints, never from its parent's (whose step is in the
  // parent's dt): a window before the fork is refused, one after it passes its digests.
  const auto before = chute_cmd({"replay", child, "--from", "0.03", "--to", "0.18", "--store", store.string()});
  INFO(before.describe());
  REQUIRE(before.exit_code == 1);
  REQUIRE_THAT(before.err, Contains("no stored checkpoint at or before flow time 0.03"));
  chute_ok({"replay", child, "--from", "0.09", "--to", "0.27", "--store", store.string()});

  // It reproduces, and a fork stopped half-way resumes to the same bits.
  REQUIRE_THAT(chute_ok({"reproduce", child, "--store", store.string()}).out,
               Contains("identical at all"));
  const fs::path again = dir.path() / "again";
  copy_store(p.store, again);
  std::vector<std::string> stopped = dt_fork(p, again);
  stopped.insert(stopped.end(), {"--steps", "2500"});
  chute_ok(stopped);
  REQUIRE_FALSE(storage::RunStore(again).status(child).finished);
  const auto resumed = chute_ok({"resume", child, "--store", again.string()});
  REQUIRE(word_after(resumed, "digest") == st.finished_at->digest);
  REQUIRE(test::read_file(storage::RunStore(again).profiles_path(child)) ==
          test::read_file(s.profiles_path(child)));
}

TEST_CASE("fork to a smaller dt at the flow start keeps its steps: no renumbering",
          "[workflows][fork]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store = dir.path() / "store";
  copy_store(p.store, store);
  const auto r = chute_ok({"fork", p.id + "@" + std::to_string(*p.status.flow_start_step),
                           "--set", "run.dt=5e-5", "--store", store.string()});
  const storage::RunStatus st = storage::RunStore(store).status(word_after(r, "run"));
  REQUIRE_THAT(st.manifest, !Contains("start_step"));
  REQUIRE(st.finished);
}
