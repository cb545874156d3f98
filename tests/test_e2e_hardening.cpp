// End-to-end tests of the hardening pass (issue 10), driving the real `chute` binary: each
// class of failure an adversarial user found — a crash on a damaged file, profiles without
// integrity, writes into the store by mistake, validation gaps, one bad run hiding the
// store — with a case that failed before and must now give a clear error, a non-zero exit
// and a store left exactly as it was (or, for resume, the right repair).
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/sha256.hpp"
#include "storage/bundle_format.hpp"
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

constexpr std::chrono::milliseconds kDeadline = 300s;

CommandResult chute_cmd(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, kDeadline);
}

fs::path manifest(const std::string& name) {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / name;
}

std::string run_id_of(const CommandResult& r) {
  INFO(r.describe());
  REQUIRE(r.out.rfind("run ", 0) == 0);
  return r.out.substr(4, 64);
}

// A refusal: exit status 1 (not a signal, not 0) and stderr naming `what`.
void require_refused(const CommandResult& r, const std::string& what) {
  INFO(r.describe());
  REQUIRE(r.signal == 0);
  REQUIRE(r.exit_code != 0);
  REQUIRE_THAT(r.err, Contains(what));
}

// e2e_flow.toml finished, or stopped after 1400 flowing steps, in a store of its own, made
// once per test process; each test works on its own copy.
struct Stored {
  ScratchDir dir;
  fs::path store;
  std::string id;
};

const Stored& stored(bool finished) {
  static std::map<bool, std::unique_ptr<Stored>> runs;
  auto& r = runs[finished];
  if (!r) {
    r = std::make_unique<Stored>();
    r->store = r->dir.path() / "store";
    std::vector<std::string> args = {
        "run", manifest("e2e_flow.toml").string(), "--store", r->store.string(), "--threads", "1"};
    if (!finished) args.insert(args.end(), {"--steps", "1400"});
    const CommandResult res = chute_cmd(args);
    INFO(res.describe());
    REQUIRE(res.exit_code == 0);
    r->id = run_id_of(res);
  }
  return *r;
}

fs::path copy_of(const Stored& s, const ScratchDir& into) {
  const fs::path to = into.path() / "store";
  fs::copy(s.store, to, fs::copy_options::recursive);
  return to;
}

void flip_byte(const fs::path& file, std::size_t at) {
  std::string bytes = test::read_file(file);
  REQUIRE(at < bytes.size());
  bytes[at] = static_cast<char>(bytes[at] ^ 0x5a);
  test::overwrite_file(file, bytes);
}

// The store's files, with the lock file (its holder's pid, rewritten by any process that
// takes it) by name only.
std::optional<test::TreeSnapshot> snapshot(const fs::path& store) {
  return test::snapshot_directory(
      store, [](const std::string& rel) { return fs::path(rel).filename() == "lock"; });
}

// The line of `chute ls` output for run `id`.
std::string ls_row(const std::string& out, const std::string& id) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(id.substr(0, 12), 0) == 0) return line;
  return "(no row for " + id + ")";
}

}  // namespace

TEST_CASE("the SHA-256 of every published profiles.h5 is in the log",
          "[e2e][hardening][profiles_integrity]") {
  const Stored& done = stored(true);
  const storage::RunStore store(done.store);
  const storage::RunStatus status = store.status(done.id);
  REQUIRE(status.finished);
  REQUIRE_FALSE(status.profiles.empty());
  CHECK(status.profiles.back().sha256 ==
        core::sha256_hex(test::read_file(store.profiles_path(done.id))));
  for (const auto& c : status.checkpoints) CHECK(core::is_sha256_hex(c.profiles_sha256));
}

TEST_CASE("a flipped byte anywhere in profiles.h5 is refused before HDF5 reads it",
          "[e2e][hardening][profiles_integrity]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(done, dir);
  const fs::path h5 = storage::RunStore(store).profiles_path(done.id);
  const std::size_t size = fs::file_size(h5);
  const std::string original = test::read_file(h5);
  // Spread over the file: superblock, object headers and attribute messages near the
  // start (where a flip used to crash libhdf5 in H5Aopen), chunk data further on.
  for (std::size_t at : {std::size_t{40}, std::size_t{300}, std::size_t{700}, std::size_t{1500},
                         size / 3, size / 2, size - 10}) {
    test::overwrite_file(h5, original);
    flip_byte(h5, at);
    const auto before = snapshot(store);
    INFO("byte " << at);
    require_refused(chute_cmd({"bursts", done.id, "--store", store.string()}), "profiles.h5");
    require_refused(chute_cmd({"diff", done.id, done.id, "--no-plot", "--store", store.string()}),
                    "profiles.h5");
    require_refused(chute_cmd({"reproduce", done.id, "--store", store.string()}), "profiles.h5");
    require_refused(chute_cmd({"export", done.id, "-o", (dir.path() / "b.bundle").string(),
                               "--store", store.string()}),
                    "profiles.h5");
    CHECK_FALSE(fs::exists(dir.path() / "b.bundle"));
    CHECK(snapshot(store) == before);
  }
}

TEST_CASE("a missing profiles.h5 is not exported without a word",
          "[e2e][hardening][profiles_integrity]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(done, dir);
  fs::remove(storage::RunStore(store).profiles_path(done.id));
  require_refused(chute_cmd({"export", done.id, "-o", (dir.path() / "b.bundle").string(), "--store",
                             store.string()}),
                  "missing");
  const CommandResult ls = chute_cmd({"ls", "--store", store.string()});
  INFO(ls.describe());
  CHECK(ls.exit_code == 1);
  CHECK_THAT(ls.out, Contains("damaged"));
}

TEST_CASE("a bundle whose profiles were altered is not imported",
          "[e2e][hardening][profiles_integrity]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path bundle = dir.path() / "run.bundle";
  const CommandResult ex =
      chute_cmd({"export", done.id, "-o", bundle.string(), "--store", done.store.string()});
  INFO(ex.describe());
  REQUIRE(ex.exit_code == 0);
  // Re-packed with valid CRCs and bundle hash, as a forger would: only the profiles'
  // recorded SHA-256 can tell.
  std::vector<std::pair<std::string, std::string>> entries;
  storage::read_bundle(bundle, [&](const std::string& name, std::string content) {
    entries.emplace_back(name, std::move(content));
  });
  for (std::size_t at : {std::size_t{200}, std::size_t{5000}}) {
    const fs::path forged = dir.path() / ("forged-" + std::to_string(at) + ".bundle");
    {
      storage::BundleWriter w(forged);
      for (auto [name, content] : entries) {
        if (name == "profiles.h5") content[at % content.size()] ^= 0x01;
        w.add(name, content);
      }
      w.commit();
    }
    const fs::path target = dir.path() / ("store-" + std::to_string(at));
    require_refused(chute_cmd({"import", forged.string(), "--store", target.string()}),
                    "profiles.h5");
    CHECK_FALSE(fs::exists(target));
  }
}

TEST_CASE("resume rebuilds profiles.h5 that do not match the last checkpoint",
          "[e2e][hardening][profiles_integrity]") {
  const Stored& stopped = stored(false);
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(stopped, dir);
  const fs::path h5 = storage::RunStore(store).profiles_path(stopped.id);
  flip_byte(h5, fs::file_size(h5) / 2);
  const CommandResult r = chute_cmd({"resume", stopped.id, "--store", store.string()});
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err + r.out, Contains("cannot be read"));
  CHECK(fs::exists(fs::path(h5.string() + ".damaged")));
  CHECK(test::read_file(h5) ==
        test::read_file(storage::RunStore(done.store).profiles_path(done.id)));
}

TEST_CASE("outputs inside the store are refused", "[e2e][hardening][output_paths]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(done, dir);
  const fs::path run_dir = store / "runs" / done.id;
  fs::create_symlink(run_dir, dir.path() / "link");
  const auto before = snapshot(store);
  const std::string s = store.string();
  for (const std::string& target :
       {(run_dir / "events.log").string(), (run_dir / "profiles.h5").string(),
        (store / "new.bundle").string(), (dir.path() / "link" / "x.bundle").string(),
        (store / "runs" / ".." / "objects" / "x").string()})
    require_refused(chute_cmd({"export", done.id, "-o", target, "--store", s}), "inside the store");
  require_refused(
      chute_cmd({"export-lammps", done.id, "-o", (store / "lammps").string(), "--store", s}),
      "inside the store");
  require_refused(chute_cmd({"plot", done.id, "-o", (run_dir / "figs").string(), "--store", s}),
                  "inside the store");
  require_refused(
      chute_cmd({"diff", done.id, done.id, "-o", (run_dir / "d.png").string(), "--store", s}),
      "inside the store");
  CHECK(snapshot(store) == before);
  const CommandResult ls = chute_cmd({"ls", "--store", s});
  CHECK(ls.exit_code == 0);
}

TEST_CASE("numeric options, verbs and paths are checked", "[e2e][hardening][validation]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const std::string m = manifest("e2e_flow.toml").string();
  const std::string s = (dir.path() / "store").string();
  require_refused(chute_cmd({"run", m, "--threads", "0", "--store", s}), "whole number >= 1");
  require_refused(chute_cmd({"run", m, "--threads", "-1", "--store", s}), "whole number >= 1");
  require_refused(chute_cmd({"run", m, "--steps", "-5", "--store", s}), "whole number >= 0");
  CHECK_FALSE(fs::exists(s));
  const std::string ds = done.store.string();
  require_refused(chute_cmd({"resume", done.id, "--until", "-1", "--store", ds}), "finite");
  require_refused(chute_cmd({"resume", done.id, "--until", "nan", "--store", ds}), "finite");
  require_refused(chute_cmd({"replay", done.id, "--burst", "-1", "--store", ds}),
                  "whole number >= 1");
  const CommandResult jobs =
      chute_cmd({"sweep", m, "--alpha", "2", "--fc", "0.5", "--jobs", "0", "--store", s});
  require_refused(jobs, "whole number >= 1");
  CHECK(jobs.err.size() < 400);
  require_refused(chute_cmd({"keys", "--alpha", "nan"}), "finite number >= 1");
  require_refused(chute_cmd({"keys", "--alpha", "0.5"}), "finite number >= 1");
  require_refused(chute_cmd({"frobnicate"}), "unknown verb \"frobnicate\"");
  require_refused(chute_cmd({"import", "/dev/zero", "--store", s}), "not a regular file");
  require_refused(chute_cmd({"run", dir.path().string(), "--store", s}), "not a regular file");
  CHECK_FALSE(fs::exists(s));
}

TEST_CASE("CHUTE_SIMD narrows the engine's instruction set to the same bits, and a bad value is refused",
          "[e2e][hardening][validation]") {
  const Stored& done = stored(true);
  const storage::RunStatus reference = storage::RunStore(done.store).status(done.id);
  REQUIRE(reference.finished);
  const std::string m = manifest("e2e_flow.toml").string();
  for (const std::string simd : {"baseline", "avx2"}) {
    INFO("CHUTE_SIMD=" << simd);
    ScratchDir dir;
    const fs::path s = dir.path() / "store";
    const CommandResult r = test::run_command(
        {"/usr/bin/env", "CHUTE_SIMD=" + simd, CHUTE_BINARY, "run", m, "--store", s.string(),
         "--threads", "1"},
        kDeadline);
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    // the same run (the instruction set is not part of its id) to the bit
    REQUIRE(run_id_of(r) == done.id);
    const storage::RunStatus status = storage::RunStore(s).status(done.id);
    REQUIRE(status.finished);
    CHECK(status.finished_at->digest == reference.finished_at->digest);
  }
  ScratchDir dir;
  const std::string s = (dir.path() / "store").string();
  require_refused(
      test::run_command({"/usr/bin/env", "CHUTE_SIMD=avx3", CHUTE_BINARY, "run", m, "--store", s},
                        kDeadline),
      "environment variable CHUTE_SIMD is 'avx3': expected baseline, avx2 or avx512");
  CHECK_FALSE(fs::exists(s));
}

TEST_CASE("one damaged run does not hide the others", "[e2e][hardening][store_robustness]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(done, dir);
  // A second, short run in the same store: the one to damage.
  const fs::path m = dir.path() / "other.toml";
  std::ofstream(m) << "preset = \"tiny\"\n[particles]\nseed = 3\n"
                   << "[run]\nduration = 0.1\nsettle_max_time = 0.2\n";
  const CommandResult other = chute_cmd({"run", m.string(), "--store", store.string()});
  INFO(other.describe());
  REQUIRE(other.exit_code == 0);
  const std::string other_id = run_id_of(other);
  const fs::path log = store / "runs" / other_id / "events.log";
  flip_byte(log, 100);
  const CommandResult ls = chute_cmd({"ls", "--store", store.string()});
  INFO(ls.describe());
  CHECK(ls.exit_code == 1);
  CHECK_THAT(ls_row(ls.out, done.id), Contains("finished"));
  CHECK_THAT(ls_row(ls.out, other_id), Contains("damaged") && Contains("events.log"));

  require_refused(chute_cmd({"ls", "--store", (dir.path() / "typo").string()}), "no store at");
  CHECK_FALSE(fs::exists(dir.path() / "typo"));
}

TEST_CASE("a renamed run folder is not taken as genuine", "[e2e][hardening][store_robustness]") {
  const Stored& stopped = stored(false);
  ScratchDir dir;
  const fs::path store = copy_of(stopped, dir);
  const std::string fake(64, 'b');
  fs::rename(store / "runs" / stopped.id, store / "runs" / fake);
  const CommandResult ls = chute_cmd({"ls", "--store", store.string()});
  CHECK(ls.exit_code == 1);
  CHECK_THAT(ls.out, Contains("renamed"));
  require_refused(chute_cmd({"resume", fake, "--store", store.string()}), "renamed");
}

TEST_CASE("resume falls back to an earlier intact checkpoint",
          "[e2e][hardening][store_robustness]") {
  const Stored& stopped = stored(false);
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(stopped, dir);
  const storage::RunStore rs(store);
  const auto latest = *rs.status(stopped.id).latest_checkpoint;
  const fs::path object = rs.objects().path_of(latest.address);
  fs::permissions(object, fs::perms::owner_write, fs::perm_options::add);
  flip_byte(object, fs::file_size(object) / 2);
  const CommandResult r = chute_cmd({"resume", stopped.id, "--store", store.string()});
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err + r.out, Contains("trying an earlier one"));
  const storage::RunStatus after = rs.status(stopped.id);
  REQUIRE(after.finished);
  CHECK(after.finished_at->digest ==
        storage::RunStore(done.store).status(done.id).finished_at->digest);
  CHECK(test::read_file(rs.profiles_path(stopped.id)) ==
        test::read_file(storage::RunStore(done.store).profiles_path(done.id)));
}

TEST_CASE("importing a good bundle repairs a damaged object",
          "[e2e][hardening][store_robustness]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path bundle = dir.path() / "run.bundle";
  REQUIRE(chute_cmd({"export", done.id, "-o", bundle.string(), "--store", done.store.string()})
              .exit_code == 0);
  const fs::path store = copy_of(done, dir);
  const storage::RunStore rs(store);
  const auto first = rs.status(done.id).checkpoints.front();
  const fs::path object = rs.objects().path_of(first.address);
  fs::permissions(object, fs::perms::owner_write, fs::perm_options::add);
  flip_byte(object, 20);
  REQUIRE_THROWS(rs.objects().get(first.address));
  const CommandResult imp = chute_cmd({"import", bundle.string(), "--store", store.string()});
  INFO(imp.describe());
  REQUIRE(imp.exit_code == 0);
  CHECK_NOTHROW(rs.objects().get(first.address));
}

TEST_CASE("a read-only store can be exported from", "[e2e][hardening][store_robustness]") {
  const Stored& done = stored(true);
  ScratchDir dir;
  const fs::path store = copy_of(done, dir);
  for (const auto& e : fs::recursive_directory_iterator(store))
    fs::permissions(e.path(),
                    fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
  fs::permissions(store, fs::perms::owner_write, fs::perm_options::remove);
  std::vector<std::string> args = {
      CHUTE_BINARY, "export",      done.id, "-o", (dir.path() / "b.bundle").string(),
      "--store",    store.string()};
  // Root ignores permissions: run the export as an unprivileged user, who may write the
  // bundle's folder but nothing in the store.
  if (::geteuid() == 0) {
    REQUIRE(fs::exists("/usr/bin/setpriv"));
    fs::permissions(dir.path(), fs::perms::all);
    args.insert(args.begin(),
                {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"});
  }
  const CommandResult ex = test::run_command(args, kDeadline);
  for (const auto& e : fs::recursive_directory_iterator(store))
    if (e.is_directory()) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add);
  fs::permissions(store, fs::perms::owner_all, fs::perm_options::add);
  INFO(ex.describe());
  CHECK(ex.exit_code == 0);
  CHECK(fs::is_regular_file(dir.path() / "b.bundle"));
}
