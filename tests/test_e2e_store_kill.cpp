// End-to-end: a run killed with SIGKILL (before or just after its creation, in finish(), or
// at pseudo-random moments) is completed by the verb the user is told to use, with the
// uninterrupted run's digest and profiles.h5, and never leaves a partial object under an
// address.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "storage/atomic_file.hpp"
#include "storage/checkpoint.hpp"
#include "storage/event_log.hpp"
#include "storage/object_store.hpp"
#include "support/e2e_store_fixture.hpp"

using namespace chute;
using namespace chute::test::e2e_store;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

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
  return [kill, w, store, run_dir](const provenance::CapturedOutput& so_far) {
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
      const bool created = store.has_created_run(ref.id);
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
      const bool has_events = store.has_created_run(ref.id);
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
