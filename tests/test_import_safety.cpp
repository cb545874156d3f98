// End-to-end: `chute import` never deletes what it did not write, an interrupted `export`
// leaves no temporary behind, two imports of one run
// into a new store both succeed, a bundle must carry the checkpoints its log needs and match
// every digest it records, and `reproduce` of a published record refuses a damaged log
// (issue 28, items 1, 3, 4, 5 and the losing import of 17). Each failed before its fix.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "storage/bundle_format.hpp"
#include "storage/event_log.hpp"
#include "storage/events.hpp"
#include "storage/run_store.hpp"
#include "support/background_process.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::Background;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// The parent run's log, its checkpoint objects and its profiles: the raw matter of the
// crafted bundles below.
struct Matter {
  std::string manifest, log, profiles;
  std::vector<storage::Event> events;
};

Matter matter(const Parent& p) {
  const storage::RunStore s(p.store);
  Matter m;
  m.manifest = p.status.manifest;
  m.log = test::read_file(s.events_path(p.id));
  m.profiles = test::read_file(s.profiles_path(p.id));
  m.events = storage::parse_event_log(m.log, s.events_path(p.id)).events;
  return m;
}

std::string encode_log(const std::vector<storage::Event>& events) {
  std::string log;
  for (const auto& e : events) log += storage::frame_record(storage::encode_event(e));
  return log;
}

std::string object_bytes(const Parent& p, const std::string& address) {
  return test::read_file(storage::RunStore(p.store).objects().path_of(address));
}

// A refusal that named `what` and left no store behind where there was none.
void require_refused_clean(const CommandResult& r, const fs::path& store, const std::string& what) {
  INFO(r.describe());
  REQUIRE(r.signal == 0);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.err, Contains(what));
  REQUIRE_FALSE(fs::exists(store));
}

}  // namespace

TEST_CASE(
    "import: a failed import into a store it created leaves the runs other processes wrote "
    "there meanwhile",
    "[workflows][import]") {
  const Parent& p = parent();
  ScratchDir dir;
  // A bundle that takes a while to check (a 200 MB entry the whole-file SHA-256 reads
  // first) and is then refused (an unknown entry): the window in which the import has
  // created the store and another process writes into it.
  const fs::path bad = dir.path() / "slow-bad.bundle";
  {
    storage::BundleWriter w(bad);
    w.add("manifest", p.status.manifest);
    w.add("padding", std::string(200u << 20, 'x'));
    w.commit();
  }
  const fs::path store = dir.path() / "new-store";
  Background import({"import", bad.string(), "--store", store.string()});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(store) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  REQUIRE(fs::exists(store));
  REQUIRE(::kill(import.pid(), SIGSTOP) == 0);
  REQUIRE(import.alive());  // stopped while it still held the new store

  // Meanwhile a run finishes in that store.
  const auto r = chute_ok({"run", wf_manifest().string(), "--store", store.string()});
  const std::string id = word_after(r, "run");

  REQUIRE(::kill(import.pid(), SIGCONT) == 0);
  REQUIRE(import.wait() == 1);  // refused
  const storage::RunStore s(store);
  REQUIRE(s.status(id).finished);
  REQUIRE_THAT(chute_ok({"digest", id, "--store", store.string()}).out, Contains(p.status.checkpoints.back().digest));
}

TEST_CASE("import: a refused import into a new store leaves no store behind", "[workflows][import]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path bad = dir.path() / "bad.bundle";
  {
    storage::BundleWriter w(bad);
    w.add("manifest", p.status.manifest);
    w.add("padding", "x");
    w.commit();
  }
  const fs::path store = dir.path() / "a" / "b" / "store";
  require_refused_clean(chute_cmd({"import", bad.string(), "--store", store.string()}), store,
                        "unknown entry padding");
  REQUIRE_FALSE(fs::exists(dir.path() / "a"));  // the folders it made for the store too
}

TEST_CASE("import: two imports of one run into a new store both succeed, and the store is whole",
          "[workflows][import]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path bundle = dir.path() / "run.bundle";
  chute_ok({"export", p.id, "-o", bundle.string(), "--all", "--store", p.store.string()});
  for (int round = 0; round < 12; ++round) {
    INFO("round " << round);
    const fs::path store = dir.path() / ("store-" + std::to_string(round));
    Background a({"import", bundle.string(), "--store", store.string()});
    Background b({"import", bundle.string(), "--store", store.string()});
    REQUIRE(a.wait() == 0);
    REQUIRE(b.wait() == 0);
    const storage::RunStore s(store);
    REQUIRE(s.status(p.id).finished);
    for (const auto& c : p.status.checkpoints)
      REQUIRE_THAT(chute_ok({"digest", p.id + "@" + std::to_string(c.step), "--store", store.string()}).out,
                   Contains(c.digest));
  }
}

TEST_CASE(
    "import: a log whose last checkpoint record names another valid object of the run is "
    "refused",
    "[workflows][import]") {
  const Parent& p = parent();
  Matter m = matter(p);
  ScratchDir dir;
  // The last Checkpointed record now names the first checkpoint's object (a valid object
  // of the run, recorded earlier with another digest).
  const std::string first = p.status.checkpoints.front().address;
  for (auto it = m.events.rbegin(); it != m.events.rend(); ++it)
    if (auto* c = std::get_if<storage::Checkpointed>(&it->body)) {
      c->address = first;
      break;
    }
  const fs::path bundle = dir.path() / "retargeted.bundle";
  {
    storage::BundleWriter w(bundle);
    w.add("manifest", m.manifest);
    w.add("events.log", encode_log(m.events));
    w.add("objects/" + first, object_bytes(p, first));
    w.add("profiles.h5", m.profiles);
    w.commit();
  }
  const fs::path store = dir.path() / "store";
  require_refused_clean(chute_cmd({"import", bundle.string(), "--store", store.string()}), store,
                        p.status.checkpoints.back().digest);
}

TEST_CASE("import: a bundle without the checkpoints its log records is refused",
          "[workflows][import]") {
  const Parent& p = parent();
  const Matter m = matter(p);
  ScratchDir dir;
  const fs::path bundle = dir.path() / "no-objects.bundle";
  {
    storage::BundleWriter w(bundle);
    w.add("manifest", m.manifest);
    w.add("events.log", m.log);
    w.add("profiles.h5", m.profiles);
    w.commit();
  }
  const fs::path store = dir.path() / "store";
  require_refused_clean(chute_cmd({"import", bundle.string(), "--store", store.string()}), store,
                        "does not carry");

  // Into a store that already holds the latest checkpoint, the same bundle adds the run.
  const fs::path holder = dir.path() / "holder";
  copy_store(p.store, holder);
  fs::remove_all(holder / "runs");
  const auto ok = chute_ok({"import", bundle.string(), "--store", holder.string()});
  REQUIRE_THAT(ok.out, Contains("imported run " + p.id));
}

TEST_CASE("import: a log that says finished but records no checkpoint is refused",
          "[workflows][import]") {
  const Parent& p = parent();
  Matter m = matter(p);
  std::vector<storage::Event> events;
  for (auto e : m.events)
    if (!std::holds_alternative<storage::Checkpointed>(e.body)) {
      e.sequence = events.size();
      events.push_back(e);
    }
  ScratchDir dir;
  const fs::path bundle = dir.path() / "no-checkpoints.bundle";
  {
    storage::BundleWriter w(bundle);
    w.add("manifest", m.manifest);
    w.add("events.log", encode_log(events));
    w.add("profiles.h5", m.profiles);
    w.commit();
  }
  const fs::path store = dir.path() / "store";
  require_refused_clean(chute_cmd({"import", bundle.string(), "--store", store.string()}), store,
                        "finished but records no checkpoint");
}

TEST_CASE("reproduce: a published record whose last log record is damaged or cut is refused",
          "[workflows][import]") {
  const Parent& p = parent();
  const Matter m = matter(p);
  ScratchDir dir;
  std::string flipped = m.log;
  flipped.back() = static_cast<char>(flipped.back() ^ 0x01);
  const std::string cut = m.log.substr(0, m.log.size() - 1);
  for (const auto& [name, log] : {std::pair{"flipped", flipped}, std::pair{"cut", cut}}) {
    INFO(name);
    const fs::path folder = dir.path() / name;
    fs::create_directories(folder);
    std::ofstream(folder / "manifest.toml", std::ios::binary) << m.manifest;
    std::ofstream(folder / "events.log", std::ios::binary) << log;
    const auto r = chute_cmd({"reproduce", folder.string(), "--until", "0.1"});
    INFO(r.describe());
    REQUIRE(r.exit_code == 1);
    REQUIRE_THAT(r.err, Contains("published record's log is damaged") &&
                            Contains((folder / "events.log").string()));
    REQUIRE_THAT(r.out, !Contains("identical"));
  }
}

TEST_CASE("import: a log whose records name files outside the run's folder is refused",
          "[workflows][import]") {
  const Parent& p = parent();
  ScratchDir dir;
  for (const std::string name : {"../../../../xy.h5", "/etc/passwd", "slices/../../x.h5",
                                 "slices/./a.h5", "profiles.h5"}) {
    INFO(name);
    Matter m = matter(p);
    storage::Event e;
    e.sequence = m.events.size();
    e.body = storage::Sliced{p.status.checkpoints[1].step, p.status.checkpoints[2].step, name, ""};
    m.events.push_back(e);
    const fs::path bundle = dir.path() / "traversal.bundle";
    {
      storage::BundleWriter w(bundle);
      w.add("manifest", m.manifest);
      w.add("events.log", encode_log(m.events));
      for (const auto& c : {p.status.checkpoints.front(), p.status.checkpoints.back()})
        w.add("objects/" + c.address, object_bytes(p, c.address));
      w.add("profiles.h5", m.profiles);
      w.commit();
    }
    const fs::path store = dir.path() / "store";
    require_refused_clean(chute_cmd({"import", bundle.string(), "--store", store.string()}),
                          store, "not a file under slices/ of the run's folder");
    // And a store whose log says so (written there by hand) is read no further by plot.
    const fs::path copied = dir.path() / "copied";
    copy_store(p.store, copied);
    std::ofstream(storage::RunStore(copied).events_path(p.id), std::ios::binary | std::ios::trunc)
        << encode_log(m.events);
    const auto plot = chute_cmd({"plot", p.id, "--slice", "0", "--store", copied.string()});
    INFO(plot.describe());
    REQUIRE(plot.exit_code != 0);
    REQUIRE_THAT(plot.err, Contains("not a file under slices/"));
    fs::remove_all(copied);
  }
}

TEST_CASE("export: a SIGTERM while the bundle is written leaves nothing in the -o folder",
          "[workflows][import]") {
  const Parent& p = parent();
  ScratchDir dir;
  // The parent exported whole (--all); each round catches the export with its temporary
  // in the folder (or tries again if it finished first).
  int caught = 0;
  for (int round = 0; round < 20 && caught < 3; ++round) {
    const fs::path out = dir.path() / ("out-" + std::to_string(round));
    fs::create_directories(out);
    Background exporter({"export", p.id, "--all", "-o", (out / "run.bundle").string(), "--store",
                         p.store.string()});
    // Stopped as soon as its temporary exists, then asked to stop, then let go.
    bool seen = false;
    for (int i = 0; i < 200000 && !seen && exporter.alive(); ++i) {
      for (const auto& e : fs::directory_iterator(out))
        seen = seen || e.path().filename().string().starts_with(".tmp-");
      if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    if (!seen || ::kill(exporter.pid(), SIGSTOP) != 0 || !exporter.alive()) {
      exporter.wait();
      continue;  // finished before it was caught: try again
    }
    ::kill(exporter.pid(), SIGTERM);
    ::kill(exporter.pid(), SIGCONT);
    const int rc = exporter.wait();
    INFO("round " << round << " exit " << rc);
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
    if (rc == 0) {
      REQUIRE(left == std::vector<std::string>{"run.bundle"});  // it had just committed
    } else {
      ++caught;
      REQUIRE(rc == 128 + SIGTERM);
      REQUIRE(left.empty());
    }
  }
  REQUIRE(caught > 0);
}

// Not a test: writes the seed bundles of tests/fuzz/corpus/fuzz_import (the shapes above)
// into $CHUTE_FUZZ_SEEDS when run by name:
//   CHUTE_FUZZ_SEEDS=tests/fuzz/corpus/fuzz_import build/tests/chute_tests "[.fuzz-seeds]"
TEST_CASE("import: write the fuzz seeds", "[.fuzz-seeds]") {
  const char* where = std::getenv("CHUTE_FUZZ_SEEDS");
  REQUIRE(where != nullptr);
  const fs::path dir(where);
  fs::create_directories(dir);
  // A small run of its own, so that the seeds are small: coarse bins, few samples.
  ScratchDir scratch;
  const fs::path small = scratch.path() / "small.toml";
  std::ofstream(small) << "preset = \"tiny\"\n[run]\nduration = 0.3\nsettle_max_time = 0.3\n"
                          "checkpoint_every = 0.1\n[output]\nprofile_every = 0.1\n"
                          "average_window = 0.2\nbin_width = 1.0\nvariance_bin_width = 2.0\n"
                          "kinetic_energy_every = 0.1\n";
  Parent p;
  p.store = scratch.path() / "store";
  p.id = word_after(chute_ok({"run", small.string(), "--store", p.store.string()}), "run");
  p.status = storage::RunStore(p.store).status(p.id);
  const Matter m = matter(p);
  const std::string first = p.status.checkpoints.front().address;
  const std::string last = p.status.checkpoints.back().address;
  auto write = [&](const std::string& name, const std::vector<storage::Event>& events,
                   const std::vector<std::string>& objects, bool profiles) {
    storage::BundleWriter w(dir / (name + ".bundle"));
    w.add("manifest", m.manifest);
    w.add("events.log", encode_log(events));
    for (const auto& a : objects) w.add("objects/" + a, object_bytes(p, a));
    if (profiles) w.add("profiles.h5", m.profiles);
    w.commit();
  };
  write("genuine-latest", m.events, {last}, true);
  write("no-objects", m.events, {}, true);
  std::vector<storage::Event> retargeted = m.events;
  for (auto it = retargeted.rbegin(); it != retargeted.rend(); ++it)
    if (auto* c = std::get_if<storage::Checkpointed>(&it->body)) {
      c->address = first;
      break;
    }
  write("retargeted", retargeted, {first}, true);
  std::vector<storage::Event> traversal = m.events;
  storage::Event e;
  e.sequence = traversal.size();
  e.body = storage::Sliced{p.status.checkpoints[1].step, p.status.checkpoints[2].step,
                           "../../../../xy.h5", ""};
  traversal.push_back(e);
  write("traversal", traversal, {first, last}, true);
  std::vector<storage::Event> unfinished(m.events.begin(), m.events.end() - 3);
  write("unfinished", unfinished, {first}, false);
}
