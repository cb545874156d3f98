// The flow start, read in one place (storage/flow_start.hpp): the FlowStarted record every
// run writes before its first checkpoint, the flow start every checkpoint carries, and the
// reading rule for logs written before the record existed; and the build each segment names.
#include <catch2/catch.hpp>

#include <algorithm>
#include <variant>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "provenance/run/fork.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/checkpoint.hpp"
#include "storage/flow_start.hpp"
#include "storage/run_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace chute::storage;
using chute::test::ScratchDir;

namespace {

std::uint64_t first_checkpoint_step(const RunStatus& s) {
  return std::min_element(s.checkpoints.begin(), s.checkpoints.end(),
                          [](const auto& a, const auto& b) { return a.step < b.step; })
      ->step;
}

// A run folder written by hand, as older versions wrote it: no FlowStarted record.
struct OldRun {
  std::string id;
  ActiveRun run;
  OldRun(RunStore& store, const std::string& manifest)
      : id(core::sha256_hex(manifest)), run(store.create_run(id, manifest)) {}
};

// The tiny preset run to its end in `store`.
provenance::RunResult tiny_run(RunStore& store) {
  const provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  return provenance::start_run(store, m, {});
}

}  // namespace

TEST_CASE("a run records its flow start before its first checkpoint, and a fork its parent's",
          "[provenance][flow_start][workflows]") {
  ScratchDir dir;
  RunStore store(dir.path() / "store");
  const provenance::RunResult r = tiny_run(store);
  REQUIRE(r.finished);
  const RunStatus status = store.status(r.run_id);
  REQUIRE(status.flow_start_step);
  const std::uint64_t start = *status.flow_start_step;
  CHECK(start > 0);  // the settling steps came first
  CHECK(start == first_checkpoint_step(status));
  CHECK(recorded_flow_start(store, status) == start);
  for (const auto& c : status.checkpoints)
    CHECK(read_checkpoint(store.objects(), c.address).flow_start_step == start);

  // In the log the record precedes every checkpoint.
  const auto events = store.read_events(r.run_id).events;
  const auto flow_started = std::find_if(events.begin(), events.end(), [](const Event& e) {
    return std::holds_alternative<FlowStarted>(e.body);
  });
  const auto checkpointed = std::find_if(events.begin(), events.end(), [](const Event& e) {
    return std::holds_alternative<Checkpointed>(e.body);
  });
  REQUIRE(flow_started != events.end());
  CHECK(flow_started < checkpointed);

  // A fork at a later checkpoint counts its flow time from the parent's flow start.
  REQUIRE(status.checkpoints.size() >= 2);
  const std::uint64_t at = status.checkpoints[1].step;
  REQUIRE(at > start);
  provenance::ForkRequest request{r.run_id, at, {"contact.friction=0.4"}, "", std::nullopt};
  const provenance::RunResult child = provenance::fork_run(store, request, {});
  REQUIRE(child.finished);
  const RunStatus forked = store.status(child.run_id);
  CHECK(forked.flow_start_step == start);
  CHECK(recorded_flow_start(store, forked) == start);
}

TEST_CASE("a run's advanced records name the build that computed them",
          "[provenance][flow_start][workflows]") {
  // A run keeps the id of the build that created it; a later build resuming it says so in
  // the segments it adds (storage/events.capnp, Advanced.build).
  ScratchDir dir;
  RunStore store(dir.path() / "store");
  const provenance::RunResult r = tiny_run(store);
  std::size_t segments = 0;
  for (const auto& e : store.read_events(r.run_id).events)
    if (const auto* a = std::get_if<Advanced>(&e.body)) {
      CHECK(a->build == provenance::build_label());
      ++segments;
    }
  CHECK(segments > 1);
  CHECK_FALSE(provenance::build_label().empty());
}

TEST_CASE("logs without a flow-started record keep their flow start",
          "[storage][flow_start]") {
  ScratchDir dir;
  RunStore store(dir.path() / "store");
  const std::string digest(64, 'd');

  // Not a fork: its flow start is its lowest checkpointed step.
  OldRun parent(store, "old parent");
  CHECK_FALSE(recorded_flow_start(store, parent.run.status()));  // still settling
  core::State state = chute::test::varied_state(20, 1);
  state.step = 600;
  const std::string at_600 = write_checkpoint(store.objects(), {state, 300});
  parent.run.append(Checkpointed{600, digest, at_600, ""});
  parent.run.append(Checkpointed{300, digest, std::string(64, 'e'), ""});
  CHECK(recorded_flow_start(store, parent.run.status()) == 300u);

  // A fork: the parent checkpoint it starts from carries the flow start.
  OldRun fork(store, "old fork");
  fork.run.append(Forked{parent.id, 600, at_600, "contact.friction = 0.4", ""});
  fork.run.append(Checkpointed{600, digest, at_600, ""});
  CHECK(recorded_flow_start(store, fork.run.status()) == 300u);

  // A fork whose parent checkpoint is not here: the parent run's flow start.
  OldRun moved(store, "old fork, parent object elsewhere");
  moved.run.append(Forked{parent.id, 900, std::string(64, 'f'), "contact.friction = 0.4", ""});
  CHECK(recorded_flow_start(store, moved.run.status()) == 300u);

  // ... and without that run either, it is not known.
  OldRun orphan(store, "old fork of a run elsewhere");
  orphan.run.append(Forked{std::string(64, '0'), 900, std::string(64, 'f'), "", ""});
  CHECK_FALSE(recorded_flow_start(store, orphan.run.status()));

  // A recorded flow start is taken as it is.
  OldRun recorded(store, "new run");
  recorded.run.append(FlowStarted{450});
  recorded.run.append(Checkpointed{450, digest, at_600, ""});
  CHECK(recorded_flow_start(store, recorded.run.status()) == 450u);
}
