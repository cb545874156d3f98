// End-to-end tests of the user workflows through the real `chute` binary (CHUTE_BINARY):
// export / import / reproduce, fork, replay, diff, sweep, and each of them killed with
// SIGKILL midway and repeated. The runs are tests/manifests/wf_flow.toml (the tiny pile,
// well under a second each); the libraries only inspect what the binary wrote.
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "storage/bundle_format.hpp"
#include "storage/checkpoint.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/run_store.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// Equal bit for bit, NaN included (== would call two NaNs different).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
         });
}

// Writes a file whole (a new one or over an old one).
void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

constexpr std::chrono::milliseconds kDeadline = 300s;  // only a hung process reaches it

fs::path wf_manifest() {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "wf_flow.toml";
}

CommandResult chute_cmd(std::vector<std::string> args,
                        std::chrono::milliseconds deadline = kDeadline) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, deadline);
}

CommandResult chute_ok(const std::vector<std::string>& args) {
  CommandResult r = chute_cmd(args);
  INFO("chute " << args.front() << ": " << r.describe());
  REQUIRE(r.exit_code == 0);
  return r;
}

// "<word> <64 hex>" lines of stdout, e.g. the "run <id> ..." and "digest <d>" lines.
std::string word_after(const CommandResult& r, const std::string& word) {
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string w, value;
    l >> w >> value;
    if (w == word && core::is_sha256_hex(value)) return value;
  }
  FAIL("no \"" << word << " <hex>\" line in: " << r.describe());
  return {};
}

// Runs the workflow manifest into a fresh store: the parent of the fork, replay and diff
// tests. One per process, so they share its second of CPU.
struct Parent {
  ScratchDir dir;
  fs::path store;
  std::string id;
  storage::RunStatus status;
};

const Parent& parent() {
  static std::unique_ptr<Parent> p;
  if (!p) {
    p = std::make_unique<Parent>();
    p->store = p->dir.path() / "store";
    const auto r = chute_ok({"run", wf_manifest().string(), "--store", p->store.string()});
    p->id = word_after(r, "run");
    p->status = storage::RunStore(p->store).status(p->id);
    REQUIRE(p->status.finished);
    REQUIRE(p->status.checkpoints.size() >= 4);
  }
  return *p;
}

void copy_store(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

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

// Sets an environment variable for the scope (TMPDIR for the scratch stores of reproduce).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::size_t entries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// The fork of the parent at its second checkpoint with less friction.
std::vector<std::string> fork_args(const Parent& p, const fs::path& store) {
  return {"fork",    p.id.substr(0, 12) + "@" + std::to_string(p.status.checkpoints[1].step),
          "--set",   "contact.friction=0.3",
          "--note",  "less friction",
          "--store", store.string()};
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

TEST_CASE(
    "workflows: a fork with less friction gets its own id, starts from the parent's "
    "checkpoint, then diverges, leaves the parent untouched and refuses a geometry change",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const storage::RunStore store(store_dir);
  const auto parent_before = test::snapshot_directory(store.run_directory(p.id));
  const auto fork_point = p.status.checkpoints[1];

  const auto r = chute_ok(fork_args(p, store_dir));
  const std::string child = word_after(r, "fork");
  REQUIRE(child != p.id);
  REQUIRE(test::snapshot_directory(store.run_directory(p.id)) == parent_before);

  const auto events = store.read_events(child).events;
  REQUIRE(events.size() >= 4);
  REQUIRE(std::holds_alternative<storage::RunCreated>(events[0].body));
  const auto* forked = std::get_if<storage::Forked>(&events[1].body);
  REQUIRE(forked != nullptr);
  REQUIRE(forked->parent_run_id == p.id);
  REQUIRE(forked->parent_step == fork_point.step);
  REQUIRE(forked->parent_checkpoint == fork_point.address);
  REQUIRE(forked->overrides == "contact.friction = 0.3\n");
  REQUIRE(forked->note == "less friction");
  // The manifest records the lineage; the id is its hash.
  const std::string& canonical = std::get<storage::RunCreated>(events[0].body).manifest;
  REQUIRE(core::sha256_hex(canonical) == child);
  REQUIRE_THAT(canonical, Contains("[fork]\nparent_checkpoint = \"" + fork_point.address +
                                   "\"\nparent_run = \"" + p.id +
                                   "\"\nparent_step = " + std::to_string(fork_point.step) +
                                   "\n[fork.set]\ncontact.friction = "));

  const auto status = store.status(child);
  REQUIRE(status.finished);
  REQUIRE(status.checkpoints.front().step == fork_point.step);
  REQUIRE(status.checkpoints.front().digest == fork_point.digest);
  REQUIRE(status.finished_at->step == p.status.finished_at->step);  // flow time continues
  std::size_t compared = 0;
  for (const auto& d : status.digests) {
    if (d.step <= fork_point.step) continue;
    const auto theirs = p.status.digest_at(d.step);
    REQUIRE(theirs);
    REQUIRE(*theirs != d.digest);
    ++compared;
  }
  REQUIRE(compared >= 2);

  // The child's profiles carry the parent's samples up to the fork, then its own.
  const auto mine = storage::read_profiles(store.profiles_path(child));
  const auto theirs = storage::read_profiles(store.profiles_path(p.id));
  REQUIRE(mine.profiles.size() == theirs.profiles.size());
  for (std::size_t k = 0; k < mine.profiles.size(); ++k) {
    REQUIRE(mine.profiles[k].step == theirs.profiles[k].step);
    REQUIRE(mine.profiles[k].time == theirs.profiles[k].time);
    if (mine.profiles[k].step <= fork_point.step)
      REQUIRE(same_bits(mine.profiles[k].profile.phi_c, theirs.profiles[k].profile.phi_c));
  }

  const auto ls = chute_ok({"ls", "--store", store_dir.string()});
  REQUIRE_THAT(ls.out,
               Contains("fork of " + p.id.substr(0, 12) + "@" + std::to_string(fork_point.step)));
  // The parent's line: finished, its whole flow time out of its duration, alpha 2, f_c 0.5.
  REQUIRE_THAT(ls.out,
               Contains(p.id.substr(0, 12) + "   finished") && Contains("0.6 / 0.6      2    0.5"));
  REQUIRE_THAT(chute_ok({"log", child, "--store", store_dir.string()}).out,
               Contains("forked  from run " + p.id));
  REQUIRE_THAT(chute_ok({"reproduce", child, "--store", store_dir.string()}).out,
               Contains("identical at all"));

  // Repeating the command finds the fork and reports it, with the same digest.
  const auto again = chute_ok(fork_args(p, store_dir));
  REQUIRE(word_after(again, "digest") == word_after(r, "digest"));

  const auto before = test::snapshot_directory(store_dir);
  const std::string at = p.id.substr(0, 12) + "@" + std::to_string(fork_point.step);
  struct Refusal {
    std::vector<std::string> args;
    std::string says;
  };
  for (const auto& bad : std::vector<Refusal>{
           {{"--set", "geometry.length=10"}, "geometry.length cannot change at a fork"},
           {{"--set", "particles.alpha=3"}, "particles.alpha cannot change at a fork"},
           {{"--set", "run.dt=1e-4"}, "run.dt cannot change at a fork"},
           {{"--set", "contact.friction=-1"}, "contact.friction"},
           {{"--set", "run.duration=0.05"}, "run.duration"},
       }) {
    std::vector<std::string> args = {"fork", at, "--store", store_dir.string()};
    args.insert(args.end(), bad.args.begin(), bad.args.end());
    const auto refused = chute_cmd(args);
    INFO(refused.describe());
    REQUIRE(refused.exit_code != 0);
    REQUIRE_THAT(refused.err, Contains(bad.says));
  }
  const auto off = chute_cmd({"fork", p.id + "@" + std::to_string(fork_point.step + 1), "--set",
                              "contact.friction=0.3", "--store", store_dir.string()});
  REQUIRE(off.exit_code != 0);
  REQUIRE_THAT(off.err, Contains("no checkpoint at step " + std::to_string(fork_point.step + 1)));
  REQUIRE(test::snapshot_directory(store_dir) == before);
}

TEST_CASE(
    "workflows: a replayed window passes the recorded digests, and its fine "
    "kinetic-energy series equals the run's at the shared steps exactly",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const storage::RunStore store(store_dir);
  // From flow time 0.1 (between the first two checkpoints) to 0.45, sampling every 40
  // steps (the run's kinetic energy is every 200, its profiles every 600).
  const auto r = chute_ok({"replay", p.id.substr(0, 12), "--from", "0.1", "--to", "0.45", "--every",
                           "0.006", "--store", store_dir.string()});
  const auto status = store.status(p.id);
  REQUIRE(status.slices.size() == 1);
  const auto slice = status.slices.front();
  const std::uint64_t flow_start = p.status.checkpoints.front().step;
  REQUIRE(slice.from_step == flow_start + 667);
  REQUIRE(slice.to_step == flow_start + 3000);
  REQUIRE(slice.output_file == "slices/" + std::to_string(slice.from_step) + "-" +
                                   std::to_string(slice.to_step) + ".h5");
  // It starts from the last checkpoint at or before the window, the run's second.
  const auto start = p.status.checkpoint_at_or_before(slice.from_step);
  REQUIRE(start->step == p.status.checkpoints[1].step);
  REQUIRE_THAT(r.out, Contains("from the checkpoint at step " + std::to_string(start->step)));
  std::size_t passed = 0;
  for (const auto& d : p.status.digests)
    if (d.step > start->step && d.step <= slice.to_step) ++passed;
  REQUIRE_THAT(r.out, Contains(std::to_string(passed) + " recorded digests verified"));

  const auto fine = storage::read_profiles(store.run_directory(p.id) / slice.output_file);
  const auto coarse = storage::read_profiles(store.profiles_path(p.id));
  REQUIRE(fine.kinetic_energy.size() == (slice.to_step - slice.from_step) / 40 + 1);
  std::map<std::uint64_t, experiments::KineticEnergySample> by_step;
  for (const auto& e : fine.kinetic_energy) by_step.emplace(e.step, e);
  std::size_t shared = 0;
  for (const auto& e : coarse.kinetic_energy) {
    if (e.step < slice.from_step || e.step > slice.to_step) continue;
    INFO("step " << e.step);
    const auto it = by_step.find(e.step);
    REQUIRE(it != by_step.end());
    REQUIRE(it->second.time == e.time);
    REQUIRE(it->second.translational == e.translational);
    REQUIRE(it->second.rotational == e.rotational);
    ++shared;
  }
  REQUIRE(shared >= 10);
  std::size_t shared_profiles = 0;
  for (const auto& c : coarse.profiles) {
    for (const auto& f : fine.profiles) {
      if (f.step != c.step) continue;
      REQUIRE(same_bits(f.profile.phi, c.profile.phi));
      REQUIRE(same_bits(f.profile.phi_c, c.profile.phi_c));
      REQUIRE(same_bits(f.profile.vx, c.profile.vx));
      REQUIRE(f.segregation.index == c.segregation.index);
      ++shared_profiles;
    }
  }
  REQUIRE(shared_profiles >= 3);

  // A window already sliced is reported, not redone; one past the run's end is refused.
  // (Replay takes the run's lock, whose file holds the pid of the last holder.)
  auto is_lock = [](const std::string& f) { return fs::path(f).filename() == "lock"; };
  const auto before = test::snapshot_directory(store_dir, is_lock);
  REQUIRE_THAT(
      chute_ok({"replay", p.id, "--from", "0.1", "--to", "0.45", "--store", store_dir.string()})
          .out,
      Contains("already recorded"));
  const auto late =
      chute_cmd({"replay", p.id, "--from", "0.5", "--to", "5", "--store", store_dir.string()});
  REQUIRE(late.exit_code != 0);
  REQUIRE_THAT(late.err, Contains("recorded steps only up to flow time 0.6"));
  REQUIRE(test::snapshot_directory(store_dir, is_lock) == before);
  REQUIRE_THAT(chute_ok({"bursts", p.id, "--store", store_dir.string()}).out, Contains("0 bursts"));
  REQUIRE(chute_cmd({"replay", p.id, "--burst", "1", "--store", store_dir.string()}).exit_code !=
          0);
}

TEST_CASE("workflows: a run diffed with itself is exactly zero, with its fork it is not",
          "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const std::string child = word_after(chute_ok(fork_args(p, store_dir)), "fork");

  // The table rows: field, L2 (z), max (z), points, L2 (z/H), max (z/H), points.
  auto rows = [](const CommandResult& r) {
    std::map<std::string, std::vector<std::string>> out;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      std::istringstream l(line);
      std::vector<std::string> cells;
      for (std::string c; l >> c;) cells.push_back(c);
      if (cells.size() == 7 && (cells[0] == "phi_c" || cells[0] == "phi" || cells[0] == "vx"))
        out[cells[0]] = cells;
    }
    return out;
  };
  const fs::path png = dir.path() / "self.png";
  const auto self = chute_ok({"diff", p.id.substr(0, 12), p.id.substr(0, 12), "-o", png.string(),
                              "--store", store_dir.string()});
  REQUIRE(fs::file_size(png) > 1000);
  // Each run's line says whether its averaged window was steady, as its summary does.
  const auto summary = storage::read_profiles(storage::RunStore(store_dir).profiles_path(p.id));
  REQUIRE(summary.summary);
  REQUIRE_THAT(self.out, Contains(summary.summary->steady.steady ? " yes" : " NOT steady"));
  const auto self_rows = rows(self);
  REQUIRE(self_rows.size() == 3);
  for (const auto& [field, cells] : self_rows) {
    INFO(field);
    REQUIRE(cells[1] == "0");
    REQUIRE(cells[2] == "0");
    REQUIRE(cells[4] == "0");
    REQUIRE(cells[5] == "0");
    REQUIRE(std::stoi(cells[3]) > 10);
  }

  const auto with_fork = chute_ok(
      {"diff", p.id, child, "--field", "phi_c,phi,vx", "--no-plot", "--store", store_dir.string()});
  bool any_nonzero = false;
  for (const auto& [field, cells] : rows(with_fork)) any_nonzero = any_nonzero || cells[1] != "0";
  REQUIRE(any_nonzero);
  REQUIRE(rows(with_fork).at("vx")[1] != "0");
  // Before the fork the two share their samples.
  for (const auto& [field, cells] : rows(chute_ok(
           {"diff", p.id, child, "--window", "0:0.1", "--no-plot", "--store", store_dir.string()})))
    REQUIRE(cells[1] == "0");

  const auto bad =
      chute_cmd({"diff", p.id, child, "--field", "phi,speed", "--store", store_dir.string()});
  REQUIRE(bad.exit_code != 0);
  REQUIRE_THAT(bad.err, Contains("unknown profile field \"speed\""));
}

TEST_CASE("workflows: a 2 x 2 sweep makes 4 runs and its figure, and a second call does nothing",
          "[workflows]") {
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  const std::vector<std::string> args = {"sweep",   wf_manifest().string(), "--alpha", "1.5,2",
                                         "--fc",    "0.3:0.5:0.2",          "--jobs",  "2",
                                         "--store", store_dir.string()};
  const auto first = chute_ok(args);
  const storage::RunStore store(store_dir);
  const auto ids = store.list_runs();
  REQUIRE(ids.size() == 4);
  for (const auto& id : ids) {
    REQUIRE(store.status(id).finished);
    REQUIRE_THAT(first.out, Contains(id.substr(0, 12)));
  }
  for (const char* row : {"1.5      0.3", "1.5      0.5", "2      0.3", "2      0.5"})
    REQUIRE_THAT(first.out, Contains(row));
  // ... and the figure of the sweep, whose path is the last line.
  const fs::path figure = first.last_out_line();
  REQUIRE(figure.extension() == ".png");
  REQUIRE(figure.parent_path() == store_dir / "plots");
  REQUIRE(test::read_file(figure).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  const auto before = test::snapshot_directory(store_dir);
  const auto second = chute_ok(args);
  REQUIRE(test::snapshot_directory(store_dir) == before);
  std::size_t done = 0;
  for (std::size_t at = second.out.find("done before"); at != std::string::npos;
       at = second.out.find("done before", at + 1))
    ++done;
  REQUIRE(done == 4);

  // A point whose box is too small for its alpha is refused before anything runs.
  const fs::path other = dir.path() / "other";
  const auto refused = chute_cmd({"sweep", wf_manifest().string(), "--alpha", "2,4", "--fc", "0.5",
                                  "--store", other.string()});
  REQUIRE(refused.exit_code != 0);
  REQUIRE_THAT(refused.err, Contains("alpha=4"));
  REQUIRE_THAT(refused.err, Contains("geometry.length"));
  REQUIRE_FALSE(fs::exists(other));
}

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
