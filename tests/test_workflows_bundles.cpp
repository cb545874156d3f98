// End-to-end workflows: export, import and reproduce: identical runs from a bundle in an
// empty store, every object and the log checked on import, and reproduce stopping at the
// first digest that differs.
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/sha256.hpp"
#include "storage/bundle_format.hpp"
#include "storage/events.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// Writes a file whole (a new one or over an old one).
void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

std::size_t entries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

}  // namespace

TEST_CASE(
    "workflows: export, import into an empty store and reproduce are identical, and a bundle "
    "with any byte changed is refused and the store is left as it was",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path bundle = dir.path() / "run.bundle";
  const auto exported =
      chute_ok({"export", p.id.substr(0, 10), "-o", bundle.string(), "--store", p.store.string()});
  REQUIRE_THAT(exported.out, Contains("2 checkpoints"));

  const fs::path fresh = dir.path() / "fresh";
  const auto imported = chute_ok({"import", bundle.string(), "--store", fresh.string()});
  REQUIRE_THAT(imported.out, Contains("imported run " + p.id));
  const storage::RunStore a(p.store), b(fresh);
  REQUIRE(b.list_runs() == std::vector<std::string>{p.id});
  REQUIRE(test::read_file(b.events_path(p.id)) == test::read_file(a.events_path(p.id)));
  REQUIRE(test::read_file(b.profiles_path(p.id)) == test::read_file(a.profiles_path(p.id)));
  REQUIRE(b.objects().list().size() == 2);  // the first and the last checkpoint

  std::set<std::uint64_t> steps;
  for (const auto& d : p.status.digests) steps.insert(d.step);
  const std::string verdict =
      "identical at all " + std::to_string(steps.size()) + " recorded steps";
  {
    ScopedEnv tmp("TMPDIR", dir.path().string());
    const auto before = test::snapshot_directory(fresh);
    const auto r = chute_ok({"reproduce", p.id.substr(0, 8), "--store", fresh.string()});
    REQUIRE_THAT(r.out, Contains(verdict));
    REQUIRE(test::snapshot_directory(fresh) == before);  // reproduce only reads the store
    REQUIRE_THAT(chute_ok({"reproduce", bundle.string()}).out, Contains(verdict));
    // Both scratch stores are gone: only the bundle and the imported store remain.
    REQUIRE(entries(dir.path()) == 2);
  }

  // Importing again changes nothing; --all carries every checkpoint.
  const auto again_before = test::snapshot_directory(fresh);
  REQUIRE_THAT(chute_ok({"import", bundle.string(), "--store", fresh.string()}).out,
               Contains("already in"));
  REQUIRE(test::snapshot_directory(fresh) == again_before);
  const fs::path all = dir.path() / "all.bundle";
  chute_ok({"export", p.id, "-o", all.string(), "--all", "--store", p.store.string()});
  const fs::path full = dir.path() / "full";
  chute_ok({"import", all.string(), "--store", full.string()});
  std::set<std::string> addresses;
  for (const auto& c : p.status.checkpoints) addresses.insert(c.address);
  REQUIRE(storage::RunStore(full).objects().list().size() == addresses.size());
  // --latest carries the last checkpoint alone: enough to resume, the run's log whole.
  const fs::path latest = dir.path() / "latest.bundle";
  REQUIRE_THAT(chute_ok({"export", p.id, "-o", latest.string(), "--latest", "--store",
                         p.store.string()})
                   .out,
               Contains("1 checkpoint "));
  const fs::path light = dir.path() / "light";
  chute_ok({"import", latest.string(), "--store", light.string()});
  const storage::RunStore lightweight(light);
  REQUIRE(lightweight.objects().list() ==
          std::vector<std::string>{p.status.latest_checkpoint->address});
  REQUIRE(test::read_file(lightweight.events_path(p.id)) == test::read_file(a.events_path(p.id)));

  const std::string original = test::read_file(bundle);
  for (std::size_t at : {std::size_t{0}, std::size_t{20}, original.size() / 3, original.size() / 2,
                         original.size() - 40, original.size() - 1}) {
    INFO("byte " << at << " of " << original.size());
    std::string bad = original;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    const fs::path tampered = dir.path() / "tampered.bundle";
    write_bytes(tampered, bad);
    const fs::path empty = dir.path() / "never";
    const auto r = chute_cmd({"import", tampered.string(), "--store", empty.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.err, Contains("tampered.bundle"));
    REQUIRE_FALSE(fs::exists(empty));
    const auto before = test::snapshot_directory(full);
    REQUIRE(chute_cmd({"import", tampered.string(), "--store", full.string()}).exit_code != 0);
    REQUIRE(test::snapshot_directory(full) == before);
    REQUIRE(chute_cmd({"reproduce", tampered.string()}).exit_code != 0);
  }
}

TEST_CASE(
    "workflows: import checks every object against its address and the log against the "
    "manifest, even in a bundle whose own checksums are intact",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path bundle = dir.path() / "run.bundle";
  chute_ok({"export", p.id, "-o", bundle.string(), "--store", p.store.string()});
  using Entries = std::vector<std::pair<std::string, std::string>>;
  Entries entries;
  storage::read_bundle(
      bundle, [&](const std::string& n, std::string c) { entries.emplace_back(n, std::move(c)); });
  REQUIRE(entries.size() == 5);  // manifest, events.log, two objects, profiles.h5
  REQUIRE(entries[2].first.starts_with("objects/"));
  REQUIRE(entries[3].first.starts_with("objects/"));

  // The bundle with `change` applied and all its checksums recomputed.
  auto forged = [&](const std::function<void(Entries&)>& change) {
    Entries e = entries;
    change(e);
    const fs::path file = dir.path() / "forged.bundle";
    storage::BundleWriter w(file);
    for (const auto& [n, c] : e) w.add(n, c);
    w.commit();
    return file;
  };
  struct Forgery {
    std::function<void(Entries&)> change;
    std::string says;
  };
  const std::vector<Forgery> forgeries = {
      // Two checkpoints under each other's addresses.
      {[](Entries& e) { std::swap(e[2].second, e[3].second); }, "does not match address"},
      {[](Entries& e) { e[0].second += "\n"; }, "manifest"},
      {[](Entries& e) { e[1].second.resize(e[1].second.size() - 3); }, "torn tail"},
      {[](Entries& e) {
         e.push_back({"objects/" + std::string(64, 'e'), e[2].second});
       },
       "not a checkpoint of the run"},
      {[](Entries& e) {
         e.push_back({"notes.txt", "hello"});
       },
       "unknown entry notes.txt"},
      {[](Entries& e) { std::swap(e[0], e[1]); }, "manifest is not its first entry"},
  };
  for (const auto& f : forgeries) {
    INFO(f.says);
    const fs::path store_dir = dir.path() / "store";
    const auto r = chute_cmd({"import", forged(f.change).string(), "--store", store_dir.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.err, Contains(f.says));
    REQUIRE_FALSE(fs::exists(store_dir));
  }
}

TEST_CASE(
    "workflows: reproduce stops at the first step whose digest differs, and notes a "
    "recording by another build but still runs",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  storage::RunStore store(store_dir);
  const std::string canonical = p.status.manifest;
  const auto& cps = p.status.checkpoints;

  // The parent's record with a wrong digest at its second checkpoint.
  {
    auto run = store.create_run(p.id, canonical);
    run.append(storage::Advanced{cps[0].step, cps[0].step, cps[0].digest});
    run.append(storage::Advanced{cps[0].step, cps[1].step, std::string(64, '0')});
    run.append(storage::Advanced{cps[1].step, cps[2].step, cps[2].digest});
  }
  const auto r = chute_cmd({"reproduce", p.id, "--store", store_dir.string()});
  INFO(r.describe());
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Contains("differs at step " + std::to_string(cps[1].step)));
  REQUIRE_THAT(r.out, Contains("recorded   " + std::string(64, '0')));
  REQUIRE_THAT(r.out, Contains("reproduced " + cps[1].digest));
  REQUIRE_THAT(r.out, Contains("identical at the 1 recorded step before it"));

  // The same parameters recorded by another commit: another id, the same physics.
  const std::string commit_line = "commit = \"";
  const auto at = canonical.find(commit_line);
  REQUIRE(at != std::string::npos);
  std::string other = canonical;
  const auto value = at + commit_line.size();
  other.replace(value, other.find('"', value) - value, std::string(40, 'f'));
  const std::string other_id = core::sha256_hex(other);
  {
    auto run = store.create_run(other_id, other);
    for (const auto& d : p.status.digests) run.append(storage::Advanced{d.step, d.step, d.digest});
  }
  std::set<std::uint64_t> steps;
  for (const auto& d : p.status.digests) steps.insert(d.step);
  const auto o = chute_ok({"reproduce", other_id.substr(0, 12), "--store", store_dir.string()});
  REQUIRE_THAT(o.out, Contains("recorded by another build than this binary"));
  REQUIRE_THAT(o.out, Contains("commit " + std::string(40, 'f')));
  REQUIRE_THAT(o.out,
               Contains("identical at all " + std::to_string(steps.size()) + " recorded steps"));
}
