// End-to-end: a run stopped half-way, or failed on a full disk, and resumed by a new
// process (with any thread count) ends with the same digest and the same profiles.h5
// bytes as one that never stopped.
#include <catch2/catch.hpp>

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/digest.hpp"
#include "storage/checkpoint.hpp"
#include "storage/object_store.hpp"
#include "support/e2e_store_fixture.hpp"

using namespace chute;
using namespace chute::test::e2e_store;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

std::set<std::pair<std::uint64_t, std::uint64_t>> touching_pairs(const core::State& s) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  for (const auto& h : s.pair_history) pairs.emplace(h.id_a, h.id_b);
  return pairs;
}

}  // namespace

TEST_CASE(
    "e2e: a run stopped half-way and resumed by a new process, with 1 or 2 threads, "
    "ends with the uninterrupted run's digest and profiles.h5 bytes",
    "[e2e]") {
  const StoredRun& ref = reference("e2e_flow.toml");
  const std::uint64_t flow_start = ref.status.checkpoints.front().step;
  const std::uint64_t end = ref.status.finished_at->step;
  REQUIRE(end - flow_start == 4000);  // 0.6 / 1.5e-4 flowing steps
  const std::string half = "2000";    // off the 667-step checkpoint schedule on purpose

  SECTION("the run is a flowing bidisperse pile whose contacts open and close") {
    const storage::RunStore store(ref.store);
    std::size_t opened = 0, closed = 0;
    for (std::size_t k = 0; k + 1 < ref.status.checkpoints.size(); ++k) {
      const auto a = touching_pairs(
          storage::read_checkpoint(store.objects(), ref.status.checkpoints[k].address).state);
      const auto b = touching_pairs(
          storage::read_checkpoint(store.objects(), ref.status.checkpoints[k + 1].address).state);
      for (const auto& p : b) opened += a.count(p) == 0;
      for (const auto& p : a) closed += b.count(p) == 0;
    }
    // Over the six flowing intervals the tiny pile makes and breaks dozens of contacts.
    CHECK(opened > 20);
    CHECK(closed > 20);
    const core::State last =
        storage::read_checkpoint(store.objects(), ref.status.latest_checkpoint->address).state;
    std::size_t fine = 0, coarse = 0;
    double vx = 0.0;
    for (std::size_t i = 0; i < last.particles.size(); ++i) {
      if (last.particles.frozen[i]) continue;
      (last.particles.species[i] == core::Species::fine ? fine : coarse) += 1;
      vx += last.particles.velocity[i].x();
    }
    CHECK(fine > 0);
    CHECK(coarse > 0);
    // Flowing down the slope (+x): the mean is about 0.2 d / sqrt(d/g) by the end.
    CHECK(vx / static_cast<double>(fine + coarse) > 0.05);
  }

  SECTION("straight, 2 threads") {
    ScratchDir dir;
    const auto r = run_chute({"run", manifest("e2e_flow.toml").string(), "--store",
                              (dir.path() / "s").string(), "--threads", "2"});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(printed_digest(r) == ref.digest);
    require_same_finished_run(dir.path() / "s", ref);
  }

  SECTION("half with 1 thread, then `resume` with 2 threads") {
    ScratchDir dir;
    const std::string s = (dir.path() / "s").string();
    const auto first = run_chute({"run", manifest("e2e_flow.toml").string(), "--store", s,
                                  "--threads", "1", "--steps", half});
    INFO(first.describe());
    REQUIRE(first.exit_code == 0);
    REQUIRE_THAT(first.out, Contains("stopped at step " + std::to_string(flow_start + 2000)));
    const std::string half_digest = printed_digest(first);
    REQUIRE_FALSE(storage::RunStore(s).status(ref.id).finished);

    const auto second = run_chute({"resume", ref.id, "--store", s, "--threads", "2"});
    INFO(second.describe());
    REQUIRE(second.exit_code == 0);
    REQUIRE_THAT(second.out, Contains("finished at step " + std::to_string(end)));
    REQUIRE(printed_digest(second) == ref.digest);
    require_same_finished_run(s, ref);
    // The off-schedule checkpoint is where the stop was; `digest` reads it back.
    const auto d =
        run_chute({"digest", ref.id + "@" + std::to_string(flow_start + 2000), "--store", s});
    REQUIRE(d.exit_code == 0);
    REQUIRE_THAT(d.out, Contains("digest " + half_digest));
  }

  SECTION("half with 2 threads, `resume --until` with 1, then `resume` with 1") {
    ScratchDir dir;
    const std::string s = (dir.path() / "s").string();
    const auto first = run_chute({"run", manifest("e2e_flow.toml").string(), "--store", s,
                                  "--threads", "2", "--steps", half});
    INFO(first.describe());
    REQUIRE(first.exit_code == 0);
    const auto second =
        run_chute({"resume", ref.id, "--store", s, "--threads", "1", "--until", "0.45"});
    INFO(second.describe());
    REQUIRE(second.exit_code == 0);
    REQUIRE_THAT(second.out, Contains("stopped at step " + std::to_string(flow_start + 3000)));
    printed_digest(second);
    const auto third = run_chute({"resume", ref.id.substr(0, 8), "--store", s, "--threads", "1"});
    INFO(third.describe());
    REQUIRE(third.exit_code == 0);
    REQUIRE(printed_digest(third) == ref.digest);
    require_same_finished_run(s, ref);
  }

  SECTION("`resume --until` a time already passed stops at once with the state's digest") {
    const StoredRun& stopped = stopped_flow_run();
    ScratchDir dir;
    copy_store(stopped.store, dir.path() / "s");
    const auto r =
        run_chute({"resume", ref.id, "--store", (dir.path() / "s").string(), "--until", "0.1"});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.out, Contains("stopped at step " + std::to_string(stopped.status.last_step)));
    REQUIRE(printed_digest(r) == stopped.digest);
  }
}

TEST_CASE(
    "e2e: a run whose files hit a full disk fails with the file and the reason, and resume "
    "completes it with the same bits",
    "[e2e]") {
  ScratchDir dir;
  const fs::path ref_store = dir.path() / "reference";
  const CommandResult ref =
      run_chute({"run", manifest("e2e_flow.toml").string(), "--store", ref_store.string()});
  const std::string ref_digest = printed_digest(ref);
  const std::string id = printed_run_id(ref);
  const std::string ref_profiles = read_bytes(ref_store / "runs" / id / "profiles.h5");

  // RLIMIT_FSIZE stands in for a full disk: a write past the limit fails with EFBIG (SIGXFSZ
  // ignored, as a full disk raises no signal). Limits at fractions of the final profiles
  // file fail while creating it, between checkpoints (a file cut short) and at the end.
  for (const double fraction : {0.3, 0.55, 0.9}) {
    const auto limit_kib =
        static_cast<long>(fraction * static_cast<double>(ref_profiles.size()) / 1024.0);
    const fs::path store = dir.path() / ("full-" + std::to_string(limit_kib));
    const std::string script = "trap '' XFSZ; ulimit -f " + std::to_string(limit_kib) + "; exec '" +
                               std::string(CHUTE_BINARY) + "' run '" +
                               manifest("e2e_flow.toml").string() + "' --store '" + store.string() +
                               "'";
    const CommandResult full = test::run_command({"/bin/bash", "-c", script}, kCommandDeadline);
    INFO("limit " << limit_kib << " KiB: " << full.describe());
    CHECK(full.signal == 0);  // an error, not a crash
    REQUIRE(full.exit_code == 1);
    CHECK_THAT(full.err, Contains("File too large") && Contains(store.string()));

    // No object under an address holds anything but its bytes; the log records the failure.
    const storage::ObjectStore objects(store / "objects");
    for (const auto& address : objects.list()) CHECK_NOTHROW(objects.get(address));
    const storage::RunStore rs(store);
    CHECK(rs.status(id).failure.has_value());

    const CommandResult resumed = run_chute({"resume", id, "--store", store.string()});
    CHECK(printed_digest(resumed) == ref_digest);
    CHECK(byte_difference(read_bytes(store / "runs" / id / "profiles.h5"), ref_profiles) == "");
  }
}
