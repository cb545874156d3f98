// Sweeps and long runs on a real one-node Slurm cluster (issue 13), started for these tests
// by tests/slurm/cluster.sh (munged, slurmctld and slurmd from a temporary folder, stopped
// by pid when the test process ends). The real `chute` binary submits; the library only
// looks at what the tasks wrote.
//
// Where Slurm cannot start (not installed, not root) the tests say so and stop; under
// CI=true (what .ci/test sets) that is a failure instead (tests/support/missing_tool.hpp).
//
// Slurm's own clock is coarse: slurmctld checks time limits, and sends the --signal
// warning, about every 30 s, and a requeued job waits 2 minutes before it may start again.
// The time-limit test therefore uses a one-minute limit and, once the task is requeued,
// lets it start at once with `scontrol update StartTime=now` (the wait is Slurm's policy,
// not part of what is tested).
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/sha256.hpp"
#include "provenance/batch/captured_command.hpp"
#include "provenance/batch/slurm_batch.hpp"
#include "provenance/batch/slurm_status.hpp"
#include "storage/object_store.hpp"
#include "storage/run_store.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"
#include "support/missing_tool.hpp"

using namespace chute;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr auto kCommandDeadline = 600s;

fs::path source(const std::string& rel) {
  return fs::path(CHUTE_SOURCE_DIR) / rel;
}

test::CommandResult run_chute(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, kCommandDeadline);
}

test::CommandResult chute_ok(const std::vector<std::string>& args) {
  auto r = run_chute(args);
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  return r;
}

// The cluster of this test process, started on first use and stopped at exit.
class Cluster {
 public:
  static Cluster& get() {
    static Cluster cluster;
    return cluster;
  }
  bool up() const { return up_; }
  const std::string& why() const { return why_; }
  const fs::path& dir() const { return dir_; }

  ~Cluster() {
    if (dir_.empty()) return;
    provenance::run_captured(
        {"bash", source("tests/slurm/cluster.sh").string(), "stop", (dir_ / "cluster").string()});
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

 private:
  Cluster() {
    // A short path: munge's socket lives in it, and socket paths are limited to 108 bytes.
    char pattern[] = "/tmp/chute-slurm-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) {
      why_ = "cannot create a temporary folder";
      return;
    }
    dir_ = pattern;
    const auto started = std::chrono::steady_clock::now();
    const auto r = provenance::run_captured(
        {"bash", source("tests/slurm/cluster.sh").string(), "start", (dir_ / "cluster").string()});
    if (r.status != 0) {
      why_ = "cluster.sh start exited " + std::to_string(r.status) + ": " + r.err + r.out;
      return;
    }
    ::setenv("SLURM_CONF", (dir_ / "cluster" / "slurm.conf").c_str(), 1);
    up_ = true;
    WARN("Slurm test cluster up in "
         << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
         << " s (" << dir_.string() << ")");
  }
  bool up_ = false;
  std::string why_;
  fs::path dir_;
};

// False (and a visible message) if the tests cannot have a cluster here.
bool have_cluster() {
  Cluster& c = Cluster::get();
  if (c.up()) return true;
  if (test::missing_tool_fails())
    FAIL("CI=true but the Slurm test cluster did not start: " << c.why());
  WARN("SKIPPED: no Slurm cluster could be started here: " << c.why());
  return false;
}

// Polls `done` every second until it is true or `limit` passes; FAILs with `describe()`.
void wait_for(const std::function<bool()>& done, std::chrono::seconds limit,
              const std::function<std::string()>& describe) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until)
      FAIL("not done after " << limit.count() << " s:\n" << describe());
    std::this_thread::sleep_for(1s);
  }
}

std::string status_text(const storage::RunStore& store, const provenance::Batch& batch) {
  std::string s;
  for (const auto& p : provenance::batch_status(store, batch))
    s += p.point.run_id.substr(0, 12) + " " + p.state + " " + p.task + " " + p.scheduler + " " +
         p.detail + "\n";
  for (const auto& e : fs::directory_iterator(batch.directory / "logs"))
    s += "--- " + e.path().filename().string() + "\n" + test::read_file(e.path());
  return s;
}

// The one batch the store holds.
provenance::Batch only_batch(const storage::RunStore& store) {
  const auto batches = provenance::list_batches(store);
  REQUIRE(batches.size() == 1);
  return batches.front();
}

bool all_finished(const storage::RunStore& store, const provenance::Batch& batch) {
  for (const auto& p : provenance::batch_status(store, batch))
    if (p.state != "finished") return false;
  return true;
}

// Every object of the store re-hashes to its address and every run's log folds.
void require_intact(const storage::RunStore& store) {
  for (const auto& address : store.objects().list()) REQUIRE_NOTHROW(store.objects().get(address));
  for (const auto& id : store.list_runs()) REQUIRE_NOTHROW(store.status(id));
}

std::string final_digest(const storage::RunStore& store, const std::string& id) {
  const auto s = store.status(id);
  REQUIRE(s.finished_at);
  return s.finished_at->digest;
}

std::size_t count_stops(const storage::RunStore& store, const std::string& id) {
  std::size_t n = 0;
  for (const auto& e : store.read_events(id).events)
    n += std::holds_alternative<storage::Stopped>(e.body) ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("slurm: a 2 x 2 sweep of tiny points is submitted, completed and gathered", "[slurm]") {
  if (!have_cluster()) return;
  test::ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  const std::vector<std::string> sweep = {
      "sweep",   source("tests/manifests/wf_flow.toml").string(),
      "--alpha", "1.5,2",
      "--fc",    "0.3,0.5",
      "--store", store_dir.string()};
  auto with = [&](std::vector<std::string> extra) {
    auto a = sweep;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const auto submitted = chute_ok(with({"--slurm", "--time", "10:00", "--cpus-per-task", "1"}));
  CHECK_THAT(submitted.out, Contains("submitted job") && Contains("4 of 4 points"));
  const storage::RunStore store(store_dir);
  const auto batch = only_batch(store);
  REQUIRE(batch.points.size() == 4);
  for (const auto& p : batch.points) CHECK_THAT(submitted.out, Contains(p.run_id));
  CHECK(fs::is_regular_file(batch.directory / "job.sh"));

  // Watching it: every point is pending, running or finished meanwhile.
  const auto watching = chute_ok(with({"--status"}));
  CHECK_THAT(watching.out, Contains("batch " + batch.name));

  wait_for([&] { return all_finished(store, batch); }, 300s,
           [&] { return status_text(store, batch); });
  // Four tasks wrote into one store at once (the test node offers four CPUs): nothing lost
  // or damaged.
  REQUIRE(store.list_runs().size() == 4);
  require_intact(store);

  const auto status = chute_ok(with({"--status"}));
  CHECK_THAT(status.out, Contains("4 of 4 finished"));
  const auto all = chute_ok({"sweep", "--status", "--store", store_dir.string()});
  CHECK_THAT(all.out, Contains("4 of 4 finished"));

  const auto gathered = chute_ok(with({"--gather"}));
  for (const char* row : {"1.5      0.3", "1.5      0.5", "2      0.3", "2      0.5"})
    CHECK_THAT(gathered.out, Contains(row));
  CHECK_THAT(gathered.out, !Contains("unfinished"));
  const fs::path figure = gathered.last_out_line();
  REQUIRE(figure.extension() == ".png");
  CHECK(test::read_file(figure).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);

  // Submitting again sends nothing: every point is finished.
  const auto again = chute_ok(with({"--slurm"}));
  CHECK_THAT(again.out, Contains("nothing to submit"));
  CHECK(provenance::read_submissions(batch).size() == 1);
}

#ifdef CHUTE_WITH_MPI
TEST_CASE("slurm: a point over 2 tasks runs on 2 MPI ranks under srun and ends at the "
          "one-process digest",
          "[slurm]") {
  if (!have_cluster()) return;
  test::ScratchDir dir;
  const std::string manifest = source("tests/manifests/e2e_flow.toml").string();
  const fs::path ref_dir = dir.path() / "reference", store_dir = dir.path() / "store";
  chute_ok({"run", manifest, "--store", ref_dir.string(), "--threads", "1"});
  const auto submitted = chute_ok({"run", manifest, "--slurm", "--ntasks", "2", "--cpus-per-task",
                                   "1", "--time", "10:00", "--store", store_dir.string()});
  CHECK_THAT(submitted.out, Contains("submitted job"));
  const storage::RunStore store(store_dir);
  const auto batch = only_batch(store);
  CHECK_THAT(test::read_file(batch.directory / "job.sh"), Contains("#SBATCH --ntasks=2\n"));
  wait_for([&] { return all_finished(store, batch); }, 180s,
           [&] { return status_text(store, batch); });
  const std::string id = batch.points.at(0).run_id;
  const storage::RunStore reference(ref_dir);
  REQUIRE(reference.list_runs().at(0) == id);
  INFO(status_text(store, batch));
  CHECK(final_digest(store, id) == final_digest(reference, id));
  CHECK(test::read_file(store.profiles_path(id)) == test::read_file(reference.profiles_path(id)));
  // it did run on two ranks: every advanced segment says so
  const auto log = chute_ok({"log", id.substr(0, 12), "--store", store_dir.string()});
  CHECK_THAT(log.out, Contains("ranks 2 threads 1"));
  CHECK_THAT(log.out, !Contains("ranks 1 threads"));
  require_intact(store);
}
#endif

TEST_CASE(
    "slurm: a run longer than its time limit stops with SIGTERM, requeues and ends at the "
    "uninterrupted digest",
    "[slurm]") {
  if (!have_cluster()) return;
  test::ScratchDir dir;
  const std::string manifest = source("tests/manifests/slurm_long.toml").string();
  // The uninterrupted reference, here, while the cluster runs the pieces.
  auto reference = std::async(std::launch::async, [&] {
    return run_chute(
        {"run", manifest, "--store", (dir.path() / "reference").string(), "--threads", "1"});
  });
  const fs::path store_dir = dir.path() / "store";
  // SIGTERM once a second of the minute has passed: the first time-limit check after that.
  const auto submitted = chute_ok({"run", manifest, "--slurm", "--time", "1:00", "--stop-before",
                                   "59", "--store", store_dir.string()});
  CHECK_THAT(submitted.out, Contains("submitted job"));
  const storage::RunStore store(store_dir);
  const auto batch = only_batch(store);
  const std::string id = batch.points.at(0).run_id;

  // Requeued after a stop, the task waits two minutes (Slurm's guard against starting a job
  // again under the credential just revoked); it is let go after 3 s instead, which is
  // safe once the revocation's second has passed.
  std::size_t released = 0;
  std::optional<std::chrono::steady_clock::time_point> requeued;
  wait_for(
      [&] {
        const auto points = provenance::batch_status(store, batch);
        if (points[0].state == "finished") return true;
        if (points[0].state != "pending" ||
            points[0].scheduler.find("BeginTime") == std::string::npos) {
          requeued.reset();
          return false;
        }
        if (!requeued) requeued = std::chrono::steady_clock::now();
        if (std::chrono::steady_clock::now() - *requeued > 3s) {
          provenance::run_captured(
              {"scontrol", "update", "JobId=" + points[0].task, "StartTime=now"});
          requeued.reset();
          ++released;
        }
        return false;
      },
      480s, [&] { return status_text(store, batch); });

  const auto ref = reference.get();
  INFO(ref.describe());
  REQUIRE(ref.exit_code == 0);
  const std::string ref_id = storage::RunStore(dir.path() / "reference").list_runs().at(0);
  REQUIRE(ref_id == id);
  INFO(status_text(store, batch));
  // It did take more than one piece, each ended by the time limit's SIGTERM.
  CHECK(count_stops(store, id) >= 1);
  CHECK(released >= 1);
  for (const auto& e : store.read_events(id).events)
    if (const auto* s = std::get_if<storage::Stopped>(&e.body)) CHECK(s->reason == "SIGTERM");
  CHECK(final_digest(store, id) == final_digest(storage::RunStore(dir.path() / "reference"), id));
  CHECK(test::read_file(store.profiles_path(id)) ==
        test::read_file(storage::RunStore(dir.path() / "reference").profiles_path(id)));
  std::string logs;
  for (const auto& e : fs::directory_iterator(batch.directory / "logs"))
    logs += test::read_file(e.path());
  CHECK_THAT(logs, Contains("requeueing"));
  require_intact(store);
}

TEST_CASE("slurm: a cancelled task stops with a checkpoint and a resubmission completes it",
          "[slurm]") {
  if (!have_cluster()) return;
  test::ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  const std::vector<std::string> sweep = {
      "sweep",   source("tests/manifests/slurm_cancel.toml").string(),
      "--alpha", "2",
      "--fc",    "0.5",
      "--store", store_dir.string()};
  auto with = [&](std::vector<std::string> extra) {
    auto a = sweep;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  chute_ok(with({"--slurm"}));
  const storage::RunStore store(store_dir);
  const auto batch = only_batch(store);
  const std::string id = batch.points.at(0).run_id;
  // The uninterrupted reference from the point's own manifest, while the task runs.
  auto reference = std::async(std::launch::async, [&] {
    return run_chute({"run", (batch.directory / "points" / "0.toml").string(), "--store",
                      (dir.path() / "reference").string(), "--threads", "1"});
  });

  // Once it flows (a checkpoint after the first), cancel the task.
  wait_for([&] { return store.has_run(id) && store.status(id).checkpoints.size() >= 2; }, 300s,
           [&] { return status_text(store, batch); });
  const std::string task = provenance::batch_status(store, batch)[0].task;
  REQUIRE(provenance::run_captured({"scancel", task}).status == 0);
  wait_for([&] { return !provenance::batch_status(store, batch)[0].active; }, 120s,
           [&] { return status_text(store, batch); });
  const auto cancelled = provenance::batch_status(store, batch)[0];
  INFO(status_text(store, batch));
  CHECK(cancelled.scheduler.rfind("CANCELLED", 0) == 0);
  // The cancel's SIGTERM reached chute, which checkpointed and recorded the stop.
  CHECK(cancelled.state == "stopped");
  REQUIRE_FALSE(store.status(id).finished);
  CHECK_THAT(chute_ok(with({"--status"})).out, Contains("stopped"));

  // Submitting the sweep again sends only the unfinished point, which resumes.
  const auto resubmitted = chute_ok(with({"--slurm"}));
  CHECK_THAT(resubmitted.out, Contains("1 of 1 points"));
  wait_for([&] { return all_finished(store, batch); }, 300s,
           [&] { return status_text(store, batch); });
  CHECK(provenance::read_submissions(batch).size() == 2);
  std::string logs;
  for (const auto& e : fs::directory_iterator(batch.directory / "logs"))
    logs += test::read_file(e.path());
  CHECK_THAT(logs, Contains("resuming run " + id));

  const auto ref = reference.get();
  INFO(ref.describe());
  REQUIRE(ref.exit_code == 0);
  CHECK(final_digest(store, id) == final_digest(storage::RunStore(dir.path() / "reference"), id));
  require_intact(store);
}
