// End-to-end: what chute tells the user about a run: `chute log` and `chute digest`, runs
// named by a prefix of their id, and the progress a running `chute run` shows.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "support/e2e_store_fixture.hpp"

using namespace chute;
using namespace chute::test::e2e_store;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;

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
