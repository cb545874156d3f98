// Signals (issue 10, item 9), end to end through the real `chute` binary: SIGTERM and
// SIGINT finish the current chunk of steps, write a checkpoint, record `stopped` and exit
// 128 + the signal, and `chute resume` then ends at the uninterrupted run's digest and
// profiles bytes; a signal while settling stops without a checkpoint and the resume starts
// over to the same bits; under `ulimit -f` the run fails with EFBIG and a `failed` record
// instead of dying of SIGXFSZ.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/sha256.hpp"
#include "storage/run_store.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr auto kDeadline = 300s;

fs::path manifest() {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "e2e_signal.toml";
}

test::CommandResult run_chute(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, kDeadline);
}

std::string digest_of(const test::CommandResult& r) {
  INFO(r.describe());
  const std::string line = r.last_out_line();
  REQUIRE(line.rfind("digest ", 0) == 0);
  REQUIRE(core::is_sha256_hex(line.substr(7)));
  return line.substr(7);
}

struct Signalled {
  int exit_code = -1;
  int signal = 0;
  std::string out, err;
  double after_signal = 0.0;  // seconds from the signal to the exit
};

// Runs `chute run` into `store` and sends `sig` as soon as `ready` says so (polled every
// 2 ms against the run's status as the store shows it; the run id is looked up once it
// exists). Output goes to files so a full pipe can never stall the child.
Signalled run_and_signal(const fs::path& store, const fs::path& scratch, int sig,
                         const std::function<bool(const storage::RunStatus&)>& ready,
                         const fs::path& run_manifest = manifest()) {
  const fs::path out = scratch / "out.txt", err = scratch / "err.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args = {
      CHUTE_BINARY, "run", run_manifest.string(), "--store", store.string(), "--threads", "1"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  REQUIRE(::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&actions);

  const storage::RunStore rs(store);
  const auto give_up = std::chrono::steady_clock::now() + kDeadline;
  bool sent = false;
  auto sent_at = std::chrono::steady_clock::now();
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > give_up) ::kill(pid, SIGKILL);
    if (!sent) {
      const auto ids = rs.list_runs();
      // A log being appended can be read mid-record: that read is retried.
      try {
        if (ids.size() == 1 && ready(rs.status(ids.front()))) {
          ::kill(pid, sig);
          sent = true;
          sent_at = std::chrono::steady_clock::now();
        }
      } catch (const std::exception&) {
      }
    }
    std::this_thread::sleep_for(2ms);
  }
  Signalled s;
  s.after_signal = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent_at).count();
  if (WIFEXITED(status)) s.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) s.signal = WTERMSIG(status);
  s.out = test::read_file(out);
  s.err = test::read_file(err);
  INFO(s.out << s.err);
  REQUIRE(sent);  // the run must not have finished before the signal could be sent
  return s;
}

}  // namespace

TEST_CASE(
    "e2e: SIGTERM and SIGINT stop a run with a checkpoint and resume completes it bit-exactly",
    "[e2e][signals]") {
  test::ScratchDir dir;
  const fs::path ref_store = dir.path() / "reference";
  const auto ref = run_chute({"run", manifest().string(), "--store", ref_store.string()});
  const std::string ref_digest = digest_of(ref);
  const std::string id = storage::RunStore(ref_store).list_runs().at(0);
  const std::string ref_profiles = test::read_file(storage::RunStore(ref_store).profiles_path(id));

  for (const int sig : {SIGTERM, SIGINT}) {
    DYNAMIC_SECTION("signal " << sig) {
      const fs::path store = dir.path() / ("store-" + std::to_string(sig));
      // 50 ms after the flow's first checkpoint: some chunks of steps into the flow, well
      // before its second checkpoint (3333 steps later) even on a fast core.
      std::optional<std::chrono::steady_clock::time_point> flowing;
      const Signalled s = run_and_signal(store, dir.path(), sig, [&](const storage::RunStatus& st) {
        if (st.checkpoints.empty()) return false;
        if (!flowing) flowing = std::chrono::steady_clock::now();
        return std::chrono::steady_clock::now() - *flowing > 50ms;
      });
      INFO(s.out << s.err);
      CHECK(s.signal == 0);  // it exited on its own, not by the signal
      REQUIRE(s.exit_code == 128 + sig);
      const std::string name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
      CHECK_THAT(s.out, Contains("stopped at step") && Contains("by " + name));
      CHECK_THAT(s.err, Contains("chute resume"));

      const storage::RunStore rs(store);
      const auto st = rs.status(id);
      REQUIRE(st.stop.has_value());
      CHECK(st.stop->reason == name);
      REQUIRE_FALSE(st.finished);
      // The stop's step is past the flow's start and has its checkpoint, recorded just
      // before the `stopped` record: off the schedule (every 3333 steps of flow) unless the
      // signal came at one of its steps.
      REQUIRE(st.latest_checkpoint);
      CHECK(st.latest_checkpoint->step == st.stop->step);
      CHECK(st.stop->step > st.checkpoints.front().step);
      const auto& events = rs.read_events(id).events;
      CHECK(storage::event_kind(events.back().body) == "stopped");

      CHECK_THAT(run_chute({"ls", "--store", store.string()}).out, Contains("stopped"));
      CHECK_THAT(
          run_chute({"log", id, "--store", store.string()}).out,
          Contains("stopped  step " + std::to_string(st.stop->step) + "  reason \"" + name + "\""));

      const auto resumed = run_chute({"resume", id, "--store", store.string()});
      CHECK(resumed.exit_code == 0);
      CHECK(digest_of(resumed) == ref_digest);
      CHECK(test::read_file(rs.profiles_path(id)) == ref_profiles);
      CHECK_FALSE(rs.status(id).stop);
    }
  }
}

TEST_CASE("e2e: SIGTERM while settling stops without a checkpoint and resume starts over",
          "[e2e][signals]") {
  test::ScratchDir dir;
  const fs::path ref_store = dir.path() / "reference";
  const std::string ref_digest =
      digest_of(run_chute({"run", manifest().string(), "--store", ref_store.string()}));

  const fs::path store = dir.path() / "store";
  // As soon as the run exists: it is building its pile or settling.
  const Signalled s =
      run_and_signal(store, dir.path(), SIGTERM, [](const storage::RunStatus&) { return true; });
  INFO(s.out << s.err);
  REQUIRE(s.exit_code == 143);
  const storage::RunStore rs(store);
  const std::string id = rs.list_runs().at(0);
  const auto st = rs.status(id);
  REQUIRE(st.stop.has_value());
  CHECK(st.checkpoints.empty());
  CHECK_THAT(s.out, Contains("stopped at step"));
  CHECK_THAT(s.out, !Contains("digest"));  // no state was recorded, so none is claimed

  const auto resumed = run_chute({"resume", id, "--store", store.string()});
  CHECK(resumed.exit_code == 0);
  CHECK(digest_of(resumed) == ref_digest);
}

TEST_CASE("e2e: under ulimit -f a run fails with EFBIG and a failed record, not SIGXFSZ",
          "[e2e][signals]") {
  test::ScratchDir dir;
  const fs::path store = dir.path() / "store";
  // The default action of SIGXFSZ kills; make sure this process does not pass on an
  // ignored one, or the test would pass without chute doing anything.
  ::signal(SIGXFSZ, SIG_DFL);
  const std::string script = "ulimit -f 16; exec '" + std::string(CHUTE_BINARY) + "' run '" +
                             manifest().string() + "' --store '" + store.string() + "'";
  const auto r = test::run_command({"/bin/sh", "-c", script}, kDeadline);
  INFO(r.describe());
  REQUIRE(r.signal == 0);
  REQUIRE(r.exit_code == 1);  // not 128 + SIGXFSZ (153)
  CHECK_THAT(r.err, Contains("File too large") && Contains(store.string()));
  const storage::RunStore rs(store);
  const auto st = rs.status(rs.list_runs().at(0));
  REQUIRE(st.failure.has_value());
  CHECK_THAT(st.failure->reason, Contains("File too large"));
}

TEST_CASE("e2e: SIGTERM while settling in long check intervals stops within seconds, and the "
          "progress line says where it got to",
          "[e2e][signals]") {
  // dt = 1e-7: the settling energy is checked every 0.5 / dt = 5e6 steps, ~15 s of this
  // pile (issue 28, item 15: the stop used to wait for the whole interval).
  test::ScratchDir dir;
  const fs::path m = dir.path() / "slow_settle.toml";
  std::ofstream(m) << "preset = \"tiny\"\n[run]\ndt = 1e-7\nsettle_max_time = 2.0\n";
  const fs::path store = dir.path() / "store";
  const auto started = std::chrono::steady_clock::now();
  const Signalled s = run_and_signal(
      store, dir.path(), SIGTERM,
      [&](const storage::RunStatus&) { return std::chrono::steady_clock::now() - started > 1500ms; },
      m);
  INFO(s.out << s.err);
  REQUIRE(s.exit_code == 143);
  CHECK(s.after_signal < 3.0);
  // The last settling line is the step it reached, not the stage's end (item 16).
  const auto last = s.err.rfind("settling");
  REQUIRE(last != std::string::npos);
  CHECK_THAT(s.err.substr(last), !Contains("step 20000000/20000000"));
}
