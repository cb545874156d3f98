// End-to-end tests of the run store: the real `chute` binary (CHUTE_BINARY) runs small
// manifests (tests/manifests/e2e_*.toml) into scratch stores, and the tests check what the
// issue promises a user: a run stopped and resumed in a new process, with any thread count,
// ends with the same digest and the same profiles.h5 bytes as one that never stopped; so
// does one killed with SIGKILL at arbitrary moments; bad input and damaged stores give an
// error naming the file and leave the store exactly as it was.
//
// The libraries are used only to look at what the binary wrote (decode a checkpoint, verify
// an object), never to produce it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "storage/atomic_file.hpp"
#include "storage/checkpoint.hpp"
#include "storage/event_log.hpp"
#include "storage/object_store.hpp"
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

// Far above any run here (a few seconds each); only a hung process reaches it.
constexpr std::chrono::milliseconds kCommandDeadline = 300s;

fs::path manifest(const std::string& name) {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / name;
}

CommandResult run_chute(std::vector<std::string> args,
                        std::chrono::milliseconds deadline = kCommandDeadline,
                        bool stderr_tty = false, const test::KillCondition& kill_when = {}) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, deadline, stderr_tty, kill_when);
}

// The digest `chute run` / `chute resume` print as their last stdout line.
std::string printed_digest(const CommandResult& r) {
  const std::string line = r.last_out_line();
  INFO(r.describe());
  REQUIRE(line.size() == 7 + 64);
  REQUIRE(line.rfind("digest ", 0) == 0);
  REQUIRE(core::is_sha256_hex(line.substr(7)));
  return line.substr(7);
}

// The id from the first stdout line of run/resume: "run <id> finished|stopped at step N".
std::string printed_run_id(const CommandResult& r) {
  std::istringstream in(r.out);
  std::string word, id;
  in >> word >> id;
  INFO(r.describe());
  REQUIRE(word == "run");
  REQUIRE(core::is_sha256_hex(id));
  return id;
}

std::string read_bytes(const fs::path& file) {
  return test::read_file(file);
}

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

// "" if equal, else where they first differ: a readable failure for 100 kB files.
std::string byte_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  const auto n = std::min(a.size(), b.size());
  std::size_t i = 0;
  while (i < n && a[i] == b[i]) ++i;
  return "sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
         ", first difference at byte " + std::to_string(i);
}

// Byte offsets of the frames of an event log (u32 payload length, two CRCs, payload).
std::vector<std::size_t> frame_starts(const std::string& log) {
  std::vector<std::size_t> starts;
  std::size_t at = 0;
  while (at + storage::kFrameHeaderBytes <= log.size()) {
    starts.push_back(at);
    const auto* u = reinterpret_cast<const unsigned char*>(log.data() + at);
    const std::uint32_t length = std::uint32_t{u[0]} | std::uint32_t{u[1]} << 8 |
                                 std::uint32_t{u[2]} << 16 | std::uint32_t{u[3]} << 24;
    at += storage::kFrameHeaderBytes + length;
  }
  REQUIRE(at == log.size());
  return starts;
}

// A store copied as a whole: the damage tests each spoil their own copy.
void copy_store(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

// A run's lock file holds the pid of its last writer, rewritten by every process that
// takes the lock: the one byte-level change a refused `resume` is allowed to make.
bool is_lock_file(const std::string& relative) {
  return fs::path(relative).filename() == "lock";
}

// A finished (or stopped) run in its own store, kept for the whole test process so that
// the test cases share the seconds it costs.
struct StoredRun {
  ScratchDir dir;
  fs::path store;
  std::string id, digest, profiles;
  storage::RunStatus status;
  std::vector<storage::Event> events;
  CommandResult result;
};

std::unique_ptr<StoredRun> make_run(const std::string& manifest_name,
                                    const std::vector<std::string>& extra_args) {
  auto run = std::make_unique<StoredRun>();
  run->store = run->dir.path() / "store";
  std::vector<std::string> args = {"run", manifest(manifest_name).string(), "--store",
                                   run->store.string()};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  run->result = run_chute(args);
  INFO(run->result.describe());
  REQUIRE(run->result.exit_code == 0);
  run->id = printed_run_id(run->result);
  run->digest = printed_digest(run->result);
  const storage::RunStore store(run->store);
  run->status = store.status(run->id);
  run->events = store.read_events(run->id).events;
  if (run->status.finished) run->profiles = read_bytes(store.profiles_path(run->id));
  return run;
}

// The uninterrupted run of a manifest with one thread: what every other way of running
// it must reproduce.
const StoredRun& reference(const std::string& manifest_name) {
  static std::map<std::string, std::unique_ptr<StoredRun>> runs;
  auto& run = runs[manifest_name];
  if (!run) run = make_run(manifest_name, {"--threads", "1"});
  REQUIRE(run->status.finished);
  return *run;
}

// e2e_flow.toml stopped after 1400 flowing steps (checkpoints at the settled start, two on
// the schedule and one where it stopped): the store the damage tests spoil.
const StoredRun& stopped_flow_run() {
  static std::unique_ptr<StoredRun> run;
  if (!run) run = make_run("e2e_flow.toml", {"--steps", "1400"});
  REQUIRE_FALSE(run->status.finished);
  return *run;
}

std::set<std::pair<std::uint64_t, std::uint64_t>> touching_pairs(const core::State& s) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  for (const auto& h : s.pair_history) pairs.emplace(h.id_a, h.id_b);
  return pairs;
}

// What a kill may leave in a store, checked after every kill: every file under objects/
// is either a complete object under its own address (decompresses and hashes to its name)
// or a temporary of an interrupted write, whose name can never be read as an address; every
// checkpoint the log names is present and decodes to the digest the log recorded, and that
// digest is the uninterrupted run's at that step. Returns the number of temporaries.
std::size_t check_store_after_kill(const fs::path& root, const StoredRun& ref) {
  const storage::RunStore store(root);
  std::size_t temporaries = 0;
  if (fs::exists(root / "objects")) {
    for (const auto& fan : fs::directory_iterator(root / "objects")) {
      const std::string prefix = fan.path().filename().string();
      INFO("objects/" << prefix);
      REQUIRE(fan.is_directory());
      REQUIRE(prefix.size() == 2);
      for (const auto& entry : fs::directory_iterator(fan.path())) {
        const std::string name = entry.path().filename().string();
        INFO("objects/" << prefix << "/" << name);
        REQUIRE(entry.is_regular_file());
        if (storage::is_temp_name(name)) {
          ++temporaries;
          continue;
        }
        REQUIRE(name.size() == 62);
        REQUIRE(core::is_sha256_hex(prefix + name));
        REQUIRE_NOTHROW(store.objects().get(prefix + name));
      }
    }
  }
  if (store.has_run(ref.id)) {
    const storage::LogContents log = store.read_events(ref.id);
    if (!log.events.empty()) {
      const storage::RunStatus status = store.status(ref.id);
      REQUIRE(status.conflicting_steps.empty());
      for (const auto& c : status.checkpoints) {
        INFO("checkpoint at step " << c.step);
        const core::State state = storage::read_checkpoint(store.objects(), c.address).state;
        REQUIRE(core::to_hex(core::state_digest(state)) == c.digest);
        REQUIRE(ref.status.digest_at(c.step) == c.digest);
      }
    }
    // Besides the three files of a run, only the profile rewrite's temporary may be left.
    for (const auto& entry : fs::directory_iterator(store.run_directory(ref.id))) {
      const std::string name = entry.path().filename().string();
      INFO("runs/" << ref.id << "/" << name);
      REQUIRE((name == "events.log" || name == "lock" || name == "profiles.h5" ||
               storage::is_temp_name(name)));
    }
  }
  return temporaries;
}

// The run is complete and is the reference's in every recorded bit.
void require_same_finished_run(const fs::path& root, const StoredRun& ref) {
  const storage::RunStore store(root);
  const storage::RunStatus status = store.status(ref.id);
  REQUIRE(status.finished);
  REQUIRE(status.finished_at->step == ref.status.finished_at->step);
  REQUIRE(status.finished_at->digest == ref.digest);
  REQUIRE(status.conflicting_steps.empty());
  REQUIRE(byte_difference(read_bytes(store.profiles_path(ref.id)), ref.profiles) == "");
  // The last canonical rewrite replaced any temporary an interrupted one left.
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(store.run_directory(ref.id)))
    files.insert(entry.path().filename().string());
  REQUIRE(files == std::set<std::string>{"events.log", "lock", "profiles.h5"});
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
    "e2e: a bad manifest is refused, naming the file and the key, and the store is "
    "left untouched",
    "[e2e]") {
  struct Case {
    const char* name;
    const char* text;
    std::vector<std::string> expected;  // in stderr
  };
  const std::vector<Case> cases = {
      {"bad_toml.toml", "preset = \"tiny\"\n[run\nduration = 0.6\n", {"bad_toml.toml:2:", "TOML"}},
      {"unknown_key.toml",
       "preset = \"tiny\"\n[run]\ndurashun = 0.6\n",
       {"unknown_key.toml:3:", "run.durashun"}},
      {"wrong_type.toml",
       "preset = \"tiny\"\n[run]\nduration = \"long\"\n",
       {"wrong_type.toml:3:", "run.duration", "float"}},
      {"dt_too_large.toml",
       "preset = \"tiny\"\n[run]\ndt = 0.01\n",
       {"dt_too_large.toml", "run.dt", "stability"}},
  };
  const StoredRun& ref = reference("e2e_flow.toml");
  ScratchDir dir;
  const fs::path existing = dir.path() / "existing";
  copy_store(ref.store, existing);
  const auto before = test::snapshot_directory(existing);
  REQUIRE(before);
  for (const auto& c : cases) {
    const fs::path file = dir.path() / c.name;
    write_bytes(file, c.text);
    for (const fs::path& store : {dir.path() / "absent", existing}) {
      INFO(c.name << " with store " << store);
      const auto r = run_chute({"run", file.string(), "--store", store.string()});
      INFO(r.describe());
      REQUIRE(r.exit_code != 0);
      REQUIRE_FALSE(r.killed);
      for (const auto& e : c.expected) REQUIRE_THAT(r.err, Contains(e));
      REQUIRE_THAT(r.out, !Contains("digest"));
      if (store == existing) {
        REQUIRE(test::snapshot_directory(existing) == before);
      } else {
        REQUIRE_FALSE(fs::exists(store));
      }
    }
  }
}

TEST_CASE(
    "e2e: `chute run` of a manifest whose run exists refuses, points to resume, and "
    "leaves the store untouched",
    "[e2e]") {
  const StoredRun& finished = reference("e2e_flow.toml");
  const StoredRun& stopped = stopped_flow_run();
  for (const StoredRun* run : {&finished, &stopped}) {
    INFO((run->status.finished ? "finished run" : "stopped run"));
    ScratchDir dir;
    const fs::path s = dir.path() / "s";
    copy_store(run->store, s);
    const auto before = test::snapshot_directory(s);
    const auto r = run_chute({"run", manifest("e2e_flow.toml").string(), "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.err, Contains("already exists"));
    REQUIRE_THAT(r.err, Contains("chute resume " + run->id.substr(0, 12)));
    REQUIRE(test::snapshot_directory(s) == before);
  }
}

TEST_CASE(
    "e2e: a run killed before, or just after, its creation is completed by the verb "
    "the user is told to use",
    "[e2e]") {
  const StoredRun& ref = reference("e2e_flow.toml");
  ScratchDir dir;
  const fs::path s = dir.path() / "s";
  const storage::RunStore store(s);
  const std::string log = read_bytes(storage::RunStore(ref.store).events_path(ref.id));
  const auto frames = frame_starts(log);
  REQUIRE(frames.size() >= 2);
  fs::create_directories(store.run_directory(ref.id));

  SECTION("killed between creating events.log and appending RunCreated: `run` starts it") {
    write_bytes(store.events_path(ref.id), "");
    const auto r = run_chute({"run", manifest("e2e_flow.toml").string(), "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(printed_digest(r) == ref.digest);
    require_same_finished_run(s, ref);
  }

  SECTION("killed while settling, after a half-written profiles.h5: `resume` starts over") {
    // RunCreated alone, as the run's own process wrote it, and the first half of a profile
    // file standing for one a kill interrupted.
    write_bytes(store.events_path(ref.id), log.substr(0, frames[1]));
    write_bytes(store.profiles_path(ref.id), ref.profiles.substr(0, ref.profiles.size() / 2));
    const auto r = run_chute({"resume", ref.id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(printed_digest(r) == ref.digest);
    require_same_finished_run(s, ref);
  }
}

TEST_CASE(
    "e2e: a run killed during finish() is finished by resume with the same digest and "
    "profiles",
    "[e2e]") {
  const StoredRun& ref = reference("e2e_flow.toml");
  ScratchDir dir;
  const fs::path s = dir.path() / "s";
  copy_store(ref.store, s);
  const storage::RunStore store(s);
  // Everything up to ProfilesWritten; Finished was not yet appended. profiles.h5 is left as
  // the kill found it: already rewritten with its summary. (A kill before ProfilesWritten
  // finds profiles.h5 as the end step's checkpoint published it: the finished file replaces
  // it only once ProfilesWritten records its hash.)
  std::size_t last_checkpoint = 0;
  for (std::size_t k = 0; k < ref.events.size(); ++k)
    if (std::holds_alternative<storage::Checkpointed>(ref.events[k].body)) last_checkpoint = k;
  REQUIRE(last_checkpoint + 3 == ref.events.size());
  const std::string log = read_bytes(store.events_path(ref.id));
  write_bytes(store.events_path(ref.id), log.substr(0, frame_starts(log)[last_checkpoint + 2]));
  REQUIRE_FALSE(store.status(ref.id).finished);

  const auto r = run_chute({"resume", ref.id, "--store", s.string()});
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.out, Contains("finished at step " + std::to_string(ref.status.last_step)));
  REQUIRE(printed_digest(r) == ref.digest);
  require_same_finished_run(s, ref);
}

TEST_CASE(
    "e2e: damaged objects and event logs are reported naming the file, and the store "
    "is left as it was",
    "[e2e]") {
  const StoredRun& stopped = stopped_flow_run();
  const StoredRun& ref = reference("e2e_flow.toml");
  const std::string& id = stopped.id;
  REQUIRE(stopped.status.checkpoints.size() == 4);
  ScratchDir dir;
  const fs::path s = dir.path() / "s";
  copy_store(stopped.store, s);
  const storage::RunStore store(s);
  const fs::path latest = store.objects().path_of(stopped.status.latest_checkpoint->address);
  const fs::path events = store.events_path(id);
  const auto& first_checkpoint = stopped.status.checkpoints.front();
  const std::string at_first = id + "@" + std::to_string(first_checkpoint.step);

  // Each of these must fail, name `file` on stderr, and change nothing (but the lock's pid).
  auto require_refused = [&](const std::vector<std::string>& verbs, const fs::path& file) {
    for (const auto& verb : verbs) {
      INFO("chute " << verb);
      const auto before = test::snapshot_directory(s, is_lock_file);
      const auto r = run_chute({verb, id, "--store", s.string()});
      INFO(r.describe());
      REQUIRE(r.exit_code != 0);
      REQUIRE_THAT(r.err, Contains(file.string()));
      REQUIRE(test::snapshot_directory(s, is_lock_file) == before);
    }
  };

  // resume does not refuse a damaged latest checkpoint (issue 10): it names it and goes on
  // from the latest intact one, to the same digest and profiles.
  auto require_resume_falls_back = [&](const fs::path& file) {
    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.err, Contains(file.string()) && Contains("trying an earlier one"));
    REQUIRE(printed_digest(r) == ref.digest);
    REQUIRE(byte_difference(read_bytes(store.profiles_path(id)), ref.profiles) == "");
  };

  SECTION("a truncated checkpoint object") {
    const std::string bytes = read_bytes(latest);
    test::overwrite_file(latest, bytes.substr(0, bytes.size() / 2));
    require_refused({"digest"}, latest);
    require_resume_falls_back(latest);
    // Checkpoints in other objects still read.
    const auto r = run_chute({"digest", at_first, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.out, Contains("digest " + first_checkpoint.digest));
  }

  SECTION("one flipped byte in a checkpoint object") {
    std::string bytes = read_bytes(latest);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
    test::overwrite_file(latest, bytes);
    require_refused({"digest"}, latest);
    require_resume_falls_back(latest);
  }

  SECTION("a truncated profiles.h5 behind a checkpoint is kept aside and recomputed") {
    // Not what a kill leaves (the file only grows), but what a full disk or a careless copy
    // can. The samples are a function of the checkpoints: resume re-runs from the first
    // one, checks the digests the log recorded on the way, and writes the same bytes.
    const fs::path profiles = store.profiles_path(id);
    const std::string bytes = read_bytes(profiles);
    const std::string damaged = bytes.substr(0, bytes.size() / 2);
    write_bytes(profiles, damaged);
    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.err, Contains(profiles.string()) && Contains("recomputing"));
    CHECK(printed_digest(r) == ref.digest);
    CHECK(byte_difference(read_bytes(profiles), ref.profiles) == "");
    fs::path aside = profiles;
    aside += ".damaged";
    CHECK(read_bytes(aside) == damaged);  // what the user had is never deleted
    CHECK(store.status(id).conflicting_steps.empty());
  }

  SECTION("a record in the middle of events.log that fails its CRC") {
    std::string log = read_bytes(events);
    const auto frames = frame_starts(log);
    const std::size_t byte = frames[3] + storage::kFrameHeaderBytes + 5;  // in record 3's payload
    log[byte] = static_cast<char>(log[byte] ^ 0x01);
    write_bytes(events, log);
    require_refused({"log", "digest", "resume"}, events);
    const auto r = run_chute({"log", id, "--store", s.string()});
    REQUIRE_THAT(r.err, Contains("record 3"));
  }

  SECTION("a torn final record: `log` and `digest` report it and work; `resume` drops it") {
    const std::string log = read_bytes(events);
    const auto frames = frame_starts(log);
    // The first half of a copy of the last record, as a kill in the middle of its write
    // would leave it.
    const std::string record = log.substr(frames.back());
    write_bytes(events, log + record.substr(0, record.size() / 2));
    const auto before = test::snapshot_directory(s);

    const auto l = run_chute({"log", id, "--store", s.string()});
    INFO(l.describe());
    REQUIRE(l.exit_code == 0);
    REQUIRE_THAT(l.err, Contains(events.string()));
    REQUIRE_THAT(l.err, Contains("torn"));
    for (std::size_t k = 0; k < frames.size(); ++k)
      REQUIRE_THAT(l.out, Contains("#" + std::to_string(k) + "  "));
    REQUIRE_THAT(l.out, !Contains("#" + std::to_string(frames.size()) + "  "));
    const auto d = run_chute({"digest", id, "--store", s.string()});
    INFO(d.describe());
    REQUIRE(d.exit_code == 0);
    REQUIRE_THAT(d.out, Contains("digest " + stopped.digest));
    REQUIRE(test::snapshot_directory(s) == before);

    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.err, Contains("torn"));
    REQUIRE(printed_digest(r) == ref.digest);
    require_same_finished_run(s, ref);
    const auto after = run_chute({"log", id, "--store", s.string()});
    REQUIRE(after.exit_code == 0);
    REQUIRE_THAT(after.err, !Contains("torn"));
  }
}

namespace {

// Files of a store whose names are TempFile temporaries: under objects/ (a checkpoint
// being written) or in a run directory (a profile rewrite).
std::set<std::string> temporaries_in(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (storage::is_temp_name(it->path().filename().string())) names.insert(it->path().string());
  return names;
}

// When a kill is sent, as the moment the test sees (on stderr or on disk) plus a delay.
enum class Anchor {
  start,             // the process started
  settling,          // "pile: ..." (built; settling begins)
  flowing,           // "settled after ..." or "resuming run ..." (flowing begins)
  checkpoint_write,  // the count-th new temporary under objects/ (mid-write)
  profiles_rewrite,  // a temporary beside profiles.h5 (finalize's or resume's rewrite)
};

struct Kill {
  Anchor anchor;
  double delay = 0.0;  // seconds after the anchor
  int count = 1;       // for checkpoint_write
};

const char* anchor_name(Anchor a) {
  switch (a) {
    case Anchor::start:
      return "start";
    case Anchor::settling:
      return "settling";
    case Anchor::flowing:
      return "flowing";
    case Anchor::checkpoint_write:
      return "checkpoint write";
    case Anchor::profiles_rewrite:
      return "profiles rewrite";
  }
  return "?";
}

test::KillCondition kill_condition(const Kill& kill, const fs::path& store, const std::string& id) {
  using Clock = std::chrono::steady_clock;
  struct Watch {
    std::optional<Clock::time_point> seen;
    std::set<std::string> old_temporaries, new_temporaries;
    // The profile rewrite reuses one temporary name, which a kill may have left: a rewrite
    // in this process shows as a new modification time.
    std::map<std::string, fs::file_time_type> old_rewrites;
  };
  auto w = std::make_shared<Watch>();
  w->old_temporaries = temporaries_in(store / "objects");
  const fs::path run_dir = store / "runs" / id;
  std::error_code ec;
  for (const auto& t : temporaries_in(run_dir)) w->old_rewrites[t] = fs::last_write_time(t, ec);
  return [kill, w, store, run_dir](const CommandResult& so_far) {
    if (!w->seen) {
      bool now = false;
      switch (kill.anchor) {
        case Anchor::start:
          now = true;
          break;
        case Anchor::settling:
          now = so_far.err.find("pile: ") != std::string::npos;
          break;
        case Anchor::flowing:
          now = so_far.err.find("settled after") != std::string::npos ||
                so_far.err.find("resuming run") != std::string::npos;
          break;
        case Anchor::checkpoint_write:
          for (const auto& t : temporaries_in(store / "objects"))
            if (!w->old_temporaries.count(t)) w->new_temporaries.insert(t);
          now = static_cast<int>(w->new_temporaries.size()) >= kill.count;
          break;
        case Anchor::profiles_rewrite:
          for (const auto& t : temporaries_in(run_dir)) {
            std::error_code ec;
            const auto it = w->old_rewrites.find(t);
            now = now || it == w->old_rewrites.end() || fs::last_write_time(t, ec) != it->second;
          }
          break;
      }
      if (now) w->seen = Clock::now();
    }
    return w->seen && std::chrono::duration<double>(Clock::now() - *w->seen).count() >= kill.delay;
  };
}

}  // namespace

TEST_CASE(
    "e2e: kill -9 at pseudo-random moments, then resume: the uninterrupted run's digest "
    "and profiles.h5, and never a partial object under an address",
    "[e2e]") {
  const StoredRun& ref = reference("e2e_kill.toml");
  REQUIRE(ref.status.checkpoints.size() ==
          31);  // settled start, 30 on schedule (the 30th is the end)
  // Phase durations of the uninterrupted run, from its events' wall-clock times, to spread
  // the delays over a phase: building and settling until the first checkpoint, then the
  // flow with a checkpoint write every 133 steps.
  const auto seconds_between = [](const storage::Event& a, const storage::Event& b) {
    return static_cast<double>(b.wall_time_ns - a.wall_time_ns) * 1e-9;
  };
  std::size_t first_checkpoint = 0;
  while (!std::holds_alternative<storage::Checkpointed>(ref.events[first_checkpoint].body))
    ++first_checkpoint;
  const double settle = seconds_between(ref.events.front(), ref.events[first_checkpoint]);
  const double flow = seconds_between(ref.events[first_checkpoint], ref.events.back());

  // A fixed seed: the same list of kills every time. Each is aimed at a moment the test
  // recognises, so it lands in the phase it is meant for whatever the machine's load; the
  // assertions hold wherever a kill lands.
  test::TestRng rng(0x6b696c6c2d39);
  struct Chain {
    const char* name;
    std::vector<Kill> kills;  // one per process: `run` first, then `resume`
  };
  std::vector<Chain> chains(4);
  chains[0].name = "while building and settling";
  chains[0].kills = {{Anchor::settling, settle * rng.uniform(0.0, 0.6)},
                     {Anchor::settling, settle * rng.uniform(0.0, 0.6)},
                     {Anchor::start, settle * rng.uniform(0.3, 1.3)}};
  chains[1].name = "while writing checkpoints";
  for (int k = 0; k < 4; ++k)
    chains[1].kills.push_back(
        {Anchor::checkpoint_write, 0.0, 1 + static_cast<int>(rng.next() % 6)});
  chains[2].name = "while flowing";
  chains[2].kills.push_back({Anchor::flowing, flow * rng.uniform(0.0, 0.9)});
  for (int k = 0; k < 3; ++k)
    chains[2].kills.push_back({Anchor::flowing, flow * rng.uniform(0.0, 0.3)});
  chains[3].name = "while finishing and while resuming";
  chains[3].kills = {{Anchor::profiles_rewrite, 0.0},  // finalize's rewrite of `run`
                     {Anchor::profiles_rewrite, 0.0},  // the truncating rewrite of `resume`
                     {Anchor::flowing, rng.uniform(0.0, 0.02)}};

  std::ostringstream summary;
  for (const auto& chain : chains) {
    INFO(chain.name);
    ScratchDir dir;
    const fs::path s = dir.path() / "s";
    const storage::RunStore store(s);
    summary << chain.name << ":";
    for (const Kill& kill : chain.kills) {
      // A kill before RunCreated leaves no run to resume: the user runs it again.
      const bool created = store.has_run(ref.id) && !store.read_events(ref.id).events.empty();
      std::vector<std::string> args = {"resume", ref.id};
      if (!created) args = {"run", manifest("e2e_kill.toml").string()};
      args.insert(args.end(), {"--store", s.string()});
      const auto r = run_chute(args, kCommandDeadline, false, kill_condition(kill, s, ref.id));
      INFO(args[0] << " to be killed " << kill.delay << " s after " << anchor_name(kill.anchor)
                   << "\n"
                   << r.describe());
      const std::size_t temporaries = check_store_after_kill(s, ref);
      if (!r.killed) {
        REQUIRE(r.exit_code == 0);
        summary << " [" << args[0] << " ended first]";
        break;
      }
      const bool has_events = store.has_run(ref.id) && !store.read_events(ref.id).events.empty();
      summary << " " << args[0] << " killed at " << anchor_name(kill.anchor) << "+"
              << static_cast<int>(kill.delay * 1e3) << "ms ("
              << (has_events
                      ? std::to_string(store.status(ref.id).checkpoints.size()) + " checkpoints"
                      : std::string("no events"))
              << (temporaries ? ", a temporary left" : "") << ");";
    }
    summary << "\n";
    const auto last = run_chute({"resume", ref.id, "--store", s.string()});
    INFO(last.describe());
    REQUIRE(last.exit_code == 0);
    REQUIRE(printed_digest(last) == ref.digest);
    check_store_after_kill(s, ref);
    require_same_finished_run(s, ref);
    // Every checkpoint the log names, read back through the CLI.
    for (const auto& c : store.status(ref.id).checkpoints) {
      const auto d =
          run_chute({"digest", ref.id + "@" + std::to_string(c.step), "--store", s.string()});
      INFO(d.describe());
      REQUIRE(d.exit_code == 0);
      REQUIRE(d.out == "step " + std::to_string(c.step) + "\ndigest " + c.digest + "\n");
    }
  }
  WARN(summary.str());
}

TEST_CASE(
    "e2e: `chute log` lists the run's events, `chute digest RUN@STEP` the digest recorded "
    "at a step, and runs are named by 6+ hex digits",
    "[e2e]") {
  const StoredRun& ref = reference("e2e_flow.toml");
  const std::string s = ref.store.string();
  const auto before = test::snapshot_directory(ref.store, is_lock_file);

  SECTION("log") {
    const auto r = run_chute({"log", ref.id, "--store", s});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.err.empty());
    std::istringstream in(r.out);
    std::string line;
    std::getline(in, line);
    REQUIRE(line == "run " + ref.id);
    std::vector<std::string> kinds;
    while (std::getline(in, line)) {
      std::istringstream words(line);
      std::string seq, time, kind;
      words >> seq >> time >> kind;
      REQUIRE(seq == "#" + std::to_string(kinds.size()));
      kinds.push_back(kind);
    }
    REQUIRE(kinds.size() == ref.events.size());
    REQUIRE(kinds.front() == "run-created");
    REQUIRE(kinds[1] == "flow-started");
    REQUIRE(kinds[kinds.size() - 2] == "profiles-written");
    REQUIRE(kinds.back() == "finished");
    for (std::size_t k = 2; k + 2 < kinds.size(); k += 2) {
      REQUIRE(kinds[k] == "advanced");
      REQUIRE(kinds[k + 1] == "checkpointed");
    }
    REQUIRE_THAT(r.out, Contains("flow-started  step " + std::to_string(*ref.status.flow_start_step)));
    REQUIRE_THAT(r.out, Contains("finished  step " + std::to_string(ref.status.last_step) +
                                 "  digest " + ref.digest));
  }

  SECTION("digest at every checkpointed step, and the latest") {
    REQUIRE(ref.status.checkpoints.size() ==
            7);  // settled start, 6 on schedule (the 6th is the end)
    for (const auto& c : ref.status.checkpoints) {
      const auto r = run_chute({"digest", ref.id + "@" + std::to_string(c.step), "--store", s});
      INFO(r.describe());
      REQUIRE(r.exit_code == 0);
      REQUIRE(r.out == "step " + std::to_string(c.step) + "\ndigest " + c.digest + "\n");
    }
    const auto latest = run_chute({"digest", ref.id, "--store", s});
    REQUIRE(latest.out ==
            "step " + std::to_string(ref.status.last_step) + "\ndigest " + ref.digest + "\n");
  }

  SECTION("digest at a step without a checkpoint, or not a step") {
    const auto r = run_chute({"digest", ref.id + "@5", "--store", s});
    INFO(r.describe());
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.err, Contains("no checkpoint at step 5"));
    REQUIRE_THAT(r.err, Contains(std::to_string(ref.status.checkpoints.front().step)));
    for (const std::string bad : {"abc", "12x", "", "-1"}) {
      const auto b = run_chute({"digest", ref.id + "@" + bad, "--store", s});
      INFO(b.describe());
      REQUIRE(b.exit_code != 0);
      REQUIRE_THAT(b.err, Contains("'" + bad + "'"));
      REQUIRE_THAT(b.err, Contains("step"));
    }
  }

  SECTION("prefixes") {
    const std::string six = ref.id.substr(0, 6);
    const auto full = run_chute({"log", ref.id, "--store", s});
    const auto short_log = run_chute({"log", six, "--store", s});
    REQUIRE(short_log.exit_code == 0);
    REQUIRE(short_log.out == full.out);
    std::string upper = ref.id.substr(0, 10);
    std::transform(upper.begin(), upper.end(), upper.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    const auto d = run_chute({"digest", upper, "--store", s});
    INFO(d.describe());
    REQUIRE(d.exit_code == 0);
    REQUIRE_THAT(d.out, Contains(ref.digest));
    // Resuming a finished run only says so.
    const auto again = run_chute({"resume", six, "--store", s});
    INFO(again.describe());
    REQUIRE(again.exit_code == 0);
    REQUIRE_THAT(again.err, Contains("already finished"));
    REQUIRE(printed_digest(again) == ref.digest);

    for (const auto& verb : {"log", "digest", "resume"}) {
      const auto five = run_chute({verb, ref.id.substr(0, 5), "--store", s});
      INFO(five.describe());
      REQUIRE(five.exit_code != 0);
      REQUIRE_THAT(five.err, Contains("too short"));
      REQUIRE_THAT(five.err, Contains("at least 6 hex digits"));
    }
    const std::string other = std::string(1, ref.id[0] == '0' ? '1' : '0') + ref.id.substr(1, 5);
    const auto none = run_chute({"log", other, "--store", s});
    REQUIRE(none.exit_code != 0);
    REQUIRE_THAT(none.err, Contains("no run matches '" + other + "'"));
  }
  // Reading verbs and a resume of a finished run write nothing (but the lock's pid).
  REQUIRE(test::snapshot_directory(ref.store, is_lock_file) == before);
}

TEST_CASE(
    "e2e: `chute run` shows progress with a rate and an ETA on stderr and ends stdout "
    "with the digest",
    "[e2e]") {
  SECTION("on a terminal") {
    // Settling alone (--steps 0) for 66667 steps on one thread: long enough for the
    // progress line to be redrawn (every 0.25 s on a terminal) with an ETA.
    ScratchDir dir;
    const auto r = run_chute({"run", manifest("e2e_progress.toml").string(), "--store",
                              (dir.path() / "s").string(), "--steps", "0", "--threads", "1"},
                             kCommandDeadline, /*stderr_tty=*/true);
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.err, Contains("settling"));
    REQUIRE_THAT(r.err, Contains("steps/s"));
    REQUIRE_THAT(r.err, Contains("ETA"));
    REQUIRE_THAT(r.err, Contains("\r\033[K"));  // redrawn in place
    REQUIRE_THAT(r.out, Contains("stopped at step"));
    printed_digest(r);
  }
  SECTION("in a log") {
    const StoredRun& ref = reference("e2e_flow.toml");
    const CommandResult& r = ref.result;
    INFO(r.describe());
    REQUIRE_THAT(r.err, Contains("settling"));
    REQUIRE_THAT(r.err, Contains("flowing"));
    REQUIRE_THAT(r.err, Contains("steps/s"));
    REQUIRE_THAT(r.err, Contains("elapsed"));
    REQUIRE(r.last_out_line() == "digest " + ref.digest);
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
