// End-to-end workflows: each verb killed with SIGKILL midway leaves the store consistent,
// and repeating it completes.
#include <catch2/catch.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "core/digest.hpp"
#include "storage/checkpoint.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// Every recorded digest of `root`'s runs is that of a state we can decode from the store,
// and no run has two digests for one step: what "consistent" means after a kill.
void require_consistent_store(const fs::path& root) {
  const storage::RunStore store(root);
  for (const auto& id : store.list_runs()) {
    INFO("run " << id);
    const auto status = store.status(id);
    REQUIRE(status.conflicting_steps.empty());
    for (const auto& c : status.checkpoints) {
      if (!store.objects().contains(c.address)) continue;  // not exported with an import
      REQUIRE(core::to_hex(core::state_digest(
                  storage::read_checkpoint(store.objects(), c.address).state)) == c.digest);
    }
  }
}

}  // namespace

TEST_CASE(
    "workflows: each verb killed midway leaves the store consistent and repeating it "
    "completes",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  ScopedEnv tmp("TMPDIR", (dir.path()).string());

  // Reference results, uninterrupted, in a copy of the parent's store.
  const fs::path ref_store = dir.path() / "ref";
  copy_store(p.store, ref_store);
  const std::string fork_digest = word_after(chute_ok(fork_args(p, ref_store)), "digest");

  for (auto delay : {150ms, 400ms}) {
    DYNAMIC_SECTION("killed after " << delay.count() << " ms") {
      const fs::path store_dir = dir.path() / ("store-" + std::to_string(delay.count()));
      copy_store(p.store, store_dir);
      const storage::RunStore parent_store(store_dir);
      const std::string parent_log = test::read_file(parent_store.events_path(p.id));
      const std::string parent_profiles = test::read_file(parent_store.profiles_path(p.id));

      // How many of the commands below the kill actually interrupted.
      std::size_t kills = 0;
      auto killed_after = [&](const std::vector<std::string>& args, std::chrono::milliseconds d) {
        const CommandResult r = chute_cmd(args, d);
        kills += r.killed ? 1 : 0;
        return r;
      };

      // fork
      killed_after(fork_args(p, store_dir), delay);
      require_consistent_store(store_dir);
      REQUIRE(word_after(chute_ok(fork_args(p, store_dir)), "digest") == fork_digest);

      // replay
      const std::vector<std::string> replay = {
          "replay", p.id,      "--from", "0.05",    "--to",
          "0.55",   "--every", "0.006",  "--store", store_dir.string()};
      const auto killed_replay = killed_after(replay, delay);
      const auto after_kill = storage::RunStore(store_dir).status(p.id);
      if (killed_replay.killed) {
        // No slice is recorded unless its file is complete.
        for (const auto& s : after_kill.slices)
          REQUIRE(fs::is_regular_file(storage::RunStore(store_dir).run_directory(p.id) /
                                      s.output_file));
      }
      chute_ok(replay);
      REQUIRE(storage::RunStore(store_dir).status(p.id).slices.size() == 1);

      // export, then import into a new store
      const fs::path bundle = dir.path() / ("b-" + std::to_string(delay.count()));
      killed_after({"export", p.id, "-o", bundle.string(), "--all", "--store", store_dir.string()},
                   delay / 4);
      REQUIRE((!fs::exists(bundle) ||
               chute_cmd({"import", bundle.string(), "--store", (dir.path() / "probe").string()})
                       .exit_code == 0));
      fs::remove_all(dir.path() / "probe");
      chute_ok({"export", p.id, "-o", bundle.string(), "--all", "--store", store_dir.string()});
      const fs::path imported = dir.path() / ("i-" + std::to_string(delay.count()));
      killed_after({"import", bundle.string(), "--store", imported.string()}, delay / 4);
      if (fs::exists(imported)) require_consistent_store(imported);
      chute_ok({"import", bundle.string(), "--store", imported.string()});
      REQUIRE(test::read_file(storage::RunStore(imported).events_path(p.id)) ==
              test::read_file(storage::RunStore(store_dir).events_path(p.id)));

      // reproduce and diff only read the store: a kill leaves it as it was
      const auto before = test::snapshot_directory(imported);
      killed_after({"reproduce", p.id, "--store", imported.string()}, delay);
      killed_after(
          {"diff", p.id, p.id, "-o", (dir.path() / "d.png").string(), "--store", imported.string()},
          delay);
      REQUIRE(test::snapshot_directory(imported) == before);
      REQUIRE_THAT(chute_ok({"reproduce", p.id, "--store", imported.string()}).out,
                   Contains("identical at all"));

      // sweep: children die with it and the repeat resumes what they left
      const fs::path sweep_store = dir.path() / ("s-" + std::to_string(delay.count()));
      const std::vector<std::string> sweep = {
          "sweep",   wf_manifest().string(), "--alpha", "1.5", "--fc", "0.3,0.5", "--jobs", "2",
          "--store", sweep_store.string()};
      killed_after(sweep, delay * 2);
      if (fs::exists(sweep_store)) require_consistent_store(sweep_store);
      chute_ok(sweep);
      const storage::RunStore swept(sweep_store);
      REQUIRE(swept.list_runs().size() == 2);
      for (const auto& id : swept.list_runs()) REQUIRE(swept.status(id).finished);

      // How many commands the kill cut short depends on the machine's speed (the rest
      // completed, also fine); at the shorter delay at least one must have been interrupted
      // for this section to have tested anything.
      WARN(kills << " of the commands were killed midway after " << delay.count() << " ms");
      if (delay == 150ms) REQUIRE(kills >= 1);
      // The parent's own records were only appended to (its Sliced event).
      REQUIRE(test::read_file(parent_store.profiles_path(p.id)) == parent_profiles);
      REQUIRE(test::read_file(parent_store.events_path(p.id)).starts_with(parent_log));
      // Nothing of the killed commands' scratch stores is left once they have run again.
      for (const auto& e : fs::directory_iterator(dir.path())) {
        const std::string name = e.path().filename().string();
        REQUIRE_FALSE(name.starts_with("chute-reproduce"));
        REQUIRE_FALSE(name.starts_with("chute-sweep"));
      }
    }
  }
}
