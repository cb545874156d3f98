// The Slurm batch folder and job script (provenance/batch/slurm_batch.hpp), without a cluster:
// array lists, the script's options and its shell syntax, the files a batch leaves in the
// store and how they read back, and requests refused before anything is written.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "provenance/batch/slurm_batch.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace std::chrono_literals;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

provenance::Batch two_points(const storage::RunStore& store) {
  return provenance::make_batch(
      store, "sweep",
      {{0, 2.0, 0.1, std::string(64, 'a'), "[particles]\nalpha = 2.0\n"},
       {1, 4.0, 0.9, std::string(64, 'b'), "[particles]\nalpha = 4.0\n"}});
}

}  // namespace

TEST_CASE("array lists compress runs of indices and read back", "[slurm_batch]") {
  using provenance::array_list;
  using provenance::parse_array_list;
  CHECK(array_list({0, 1, 2, 3}) == "0-3");
  CHECK(array_list({5, 0, 2, 3, 9, 2}) == "0,2-3,5,9");
  CHECK(parse_array_list("0,2-3,5,9") == std::vector<std::size_t>{0, 2, 3, 5, 9});
  CHECK(parse_array_list("0-3%2") == std::vector<std::size_t>{0, 1, 2, 3});
  CHECK_THROWS_WITH(parse_array_list("1-x"), Contains("not an array index"));
  CHECK_THROWS_WITH(parse_array_list("5-2"), Contains("bad range"));
}

TEST_CASE("the job script asks Slurm for the signal, requeue and resources, and is valid bash",
          "[slurm_batch]") {
  test::ScratchDir dir;
  const storage::RunStore store(dir.path() / "store");
  const auto batch = two_points(store);
  CHECK(batch.name.rfind("sweep-", 0) == 0);
  CHECK(batch.name.size() == 6 + 12);
  CHECK(batch.directory == fs::absolute(store.root()) / "slurm" / batch.name);

  provenance::SlurmRequest r;
  r.partition = "long";
  r.time = "2-00:00:00";
  r.cpus_per_task = 8;
  r.stop_before_s = 300;
  r.sbatch_args = {"--mem=8G", "--account=granular"};
  const std::string s = provenance::job_script(batch, r, "/opt/chute/bin/chute", store.root());
  for (const char* line :
       {"#SBATCH --signal=B:TERM@300\n", "#SBATCH --requeue\n", "#SBATCH --partition=long\n",
        "#SBATCH --time=2-00:00:00\n", "#SBATCH --cpus-per-task=8\n", "#SBATCH --ntasks=1\n",
        "#SBATCH --mem=8G\n", "#SBATCH --account=granular\n", "#SBATCH --open-mode=append\n",
        "chute='/opt/chute/bin/chute'\n", "scontrol requeue"})
    CHECK_THAT(s, Contains(line));
  CHECK_THAT(s, Contains("#SBATCH --output=" + batch.directory.string() + "/logs/%A_%a.out"));
  CHECK_THAT(s, Contains("  0) run=" + std::string(64, 'a')));
  CHECK_THAT(s, Contains("  1) run=" + std::string(64, 'b')));
  CHECK_THAT(s, Contains("--continue --expect-id \"$run\""));
  // Every #SBATCH line comes before the first command, or sbatch ignores it.
  CHECK(s.rfind("#SBATCH") < s.find("\nset -u"));

  provenance::write_batch(batch, s);
  const auto syntax = test::run_command({"/bin/bash", "-n", (batch.directory / "job.sh").string()},
                                        std::chrono::milliseconds(10s));
  INFO(syntax.describe());
  CHECK(syntax.exit_code == 0);
  CHECK((fs::status(batch.directory / "job.sh").permissions() & fs::perms::owner_exec) !=
        fs::perms::none);
  CHECK(test::read_file(batch.directory / "points" / "1.toml") == "[particles]\nalpha = 4.0\n");

  // Run as a task outside Slurm, it says what it needs.
  const auto outside = test::run_command({"/bin/bash", (batch.directory / "job.sh").string()},
                                         std::chrono::milliseconds(10s));
  CHECK(outside.exit_code != 0);
  CHECK_THAT(outside.err, Contains("Slurm array task"));
}

TEST_CASE("a batch reads back from the store with its submissions", "[slurm_batch]") {
  test::ScratchDir dir;
  const storage::RunStore store(dir.path() / "store");
  CHECK(provenance::list_batches(store).empty());
  const auto batch = two_points(store);
  provenance::write_batch(batch, provenance::job_script(batch, {}, "/bin/chute", store.root()));
  provenance::record_submission(batch, {"17", {0, 1}});
  provenance::record_submission(batch, {"9", {1}});
  provenance::record_submission(batch, {"123", {1}});
  CHECK_THROWS_WITH(provenance::record_submission(batch, {"12;x", {0}}), Contains("not a job id"));

  const auto batches = provenance::list_batches(store);
  REQUIRE(batches.size() == 1);
  CHECK(batches[0].name == batch.name);
  REQUIRE(batches[0].points.size() == 2);
  CHECK(batches[0].points[1].index == 1);
  CHECK(batches[0].points[1].alpha == 4.0);
  CHECK(batches[0].points[1].coarse_mass_fraction == 0.9);
  CHECK(batches[0].points[1].run_id == std::string(64, 'b'));
  const auto subs = provenance::read_submissions(batches[0]);
  REQUIRE(subs.size() == 3);
  // In submission (job id) order, so the latest submission of a point is the last one.
  CHECK(subs[0].job_id == "9");
  CHECK(subs[1].job_id == "17");
  CHECK(subs[1].tasks == std::vector<std::size_t>{0, 1});
  CHECK(subs[2].job_id == "123");

  // A damaged points file is named.
  test::overwrite_file(batch.directory / "points.tsv", "0\t2\tnot-a-run\n");
  CHECK_THROWS_WITH(provenance::list_batches(store), Contains("points.tsv:1"));
}

TEST_CASE("requests Chute cannot honour are refused before anything is written", "[slurm_batch]") {
  test::ScratchDir dir;
  const storage::RunStore store(dir.path() / "store");
  const auto batch = two_points(store);
  provenance::SlurmRequest r;
  r.ntasks = 0;
  CHECK_THROWS_WITH(provenance::job_script(batch, r, "/bin/chute", store.root()),
                    Contains("--ntasks 0: expected 1 or more"));
  r = {};
  r.time = "1:00\n#SBATCH --exclusive";
  CHECK_THROWS_WITH(provenance::job_script(batch, r, "/bin/chute", store.root()),
                    Contains("--time must not contain a line break"));
  r = {};
  r.sbatch_args = {"mem=4G"};
  CHECK_THROWS_WITH(provenance::job_script(batch, r, "/bin/chute", store.root()),
                    Contains("expected one sbatch option"));
  CHECK_FALSE(fs::exists(store.root()));
}

TEST_CASE("a point over several tasks runs as MPI ranks under srun, and one task runs chute itself",
          "[slurm_batch]") {
  test::ScratchDir dir;
  const storage::RunStore store(dir.path() / "store");
  const auto batch = two_points(store);
  provenance::SlurmRequest r;
  r.cpus_per_task = 4;
  const std::string one = provenance::job_script(batch, r, "/bin/chute", store.root());
  CHECK_THAT(one, Contains("#SBATCH --ntasks=1\n"));
  CHECK_THAT(one, !Contains("srun"));
  r.ntasks = 8;
#ifdef CHUTE_WITH_MPI
  const std::string many = provenance::job_script(batch, r, "/bin/chute", store.root());
  CHECK_THAT(many, Contains("#SBATCH --ntasks=8\n"));
  CHECK_THAT(many, Contains("#SBATCH --cpus-per-task=4\n"));
  // srun starts the ranks, each with its cores, and chute runs its threads on them
  CHECK_THAT(many, Contains("srun --mpi=pmix --ntasks=\"${SLURM_NTASKS:-8}\" "
                            "--cpus-per-task=\"${SLURM_CPUS_PER_TASK:-1}\" "
                            "--kill-on-bad-exit=1 \\\n  \"$chute\" run "));
  CHECK_THAT(many, Contains("--threads \"${SLURM_CPUS_PER_TASK:-1}\" &\n"));
  CHECK(many.rfind("#SBATCH") < many.find("\nset -u"));
  provenance::write_batch(batch, many);
  const auto syntax = test::run_command({"/bin/bash", "-n", (batch.directory / "job.sh").string()},
                                        std::chrono::milliseconds(10000));
  INFO(syntax.describe());
  CHECK(syntax.exit_code == 0);
#else
  CHECK_THROWS_WITH(provenance::job_script(batch, r, "/bin/chute", store.root()),
                    Contains("built without MPI"));
#endif
}

TEST_CASE("hostile store paths: refused with a line break, quoted otherwise, never run",
          "[slurm_batch]") {
  test::ScratchDir dir;
  const fs::path canary = dir.path() / "canary";
  // Spaces, quotes, $() and backticks reach the script as text; none of them runs.
  for (const std::string name :
       std::vector<std::string>{"with space", "it's", "dollar $(touch " + canary.string() + ")",
        "tick `touch " + canary.string() + "`", "semi; touch " + canary.string()}) {
    INFO(name);
    const storage::RunStore store(dir.path() / name / "store");
    const auto batch = two_points(store);
    const std::string s =
        provenance::job_script(batch, provenance::SlurmRequest{}, "/opt/chute", store.root());
    provenance::write_batch(batch, s);
    const fs::path job = batch.directory / "job.sh";
    const auto syntax = test::run_command({"/bin/bash", "-n", job.string()}, std::chrono::milliseconds(10s));
    CHECK(syntax.exit_code == 0);
    // The variable lines give the exact path back; running the whole script outside Slurm
    // stops at the task check, having run nothing else.
    const auto vars = test::run_command(
        {"/bin/bash", "-c", "eval \"$(sed -n '/^set -u$/,/^batch=/p' \"$1\")\"; printf %s \"$store\"",
         "x", job.string()},
        std::chrono::milliseconds(10s));
    CHECK(vars.out == fs::absolute(store.root()).string());
    test::run_command({"/bin/bash", job.string()}, std::chrono::milliseconds(10s));
    // The #SBATCH --output value is one word for sbatch: quoted where it has a space.
    const std::string output = "#SBATCH --output=";
    const std::string line = s.substr(s.find(output), s.find('\n', s.find(output)) - s.find(output));
    if (line.find(' ') != std::string::npos) CHECK(line.starts_with(output + "\""));
  }
  CHECK_FALSE(fs::exists(canary));
  for (const std::string name : std::vector<std::string>{"new\nline", "cr\rhere", "tab\there"}) {
    INFO(name);
    const storage::RunStore store(dir.path() / name / "store");
    const auto batch = two_points(store);
    CHECK_THROWS_WITH(
        provenance::job_script(batch, provenance::SlurmRequest{}, "/opt/chute", store.root()),
        Contains("line break or another control character"));
  }
}

TEST_CASE("paths are quoted for the shell", "[slurm_batch]") {
  CHECK(provenance::shell_quote("/a b/c") == "'/a b/c'");
  CHECK(provenance::shell_quote("it's") == "'it'\\''s'");
}

TEST_CASE("chute refuses --slurm requests it cannot honour and leaves no store behind",
          "[slurm_batch][e2e]") {
  test::ScratchDir dir;
  const fs::path store = dir.path() / "store";
  const std::string m =
      (fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "wf_flow.toml").string();
  auto refused = [&](std::vector<std::string> args, const std::string& message) {
    args.insert(args.begin(), CHUTE_BINARY);
    args.insert(args.end(), {"--store", store.string()});
    const auto r = test::run_command(args, std::chrono::milliseconds(60s));
    INFO(r.describe());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Contains(message));
    CHECK_FALSE(fs::exists(store));
  };
  refused({"run", m, "--slurm", "--ntasks", "0"}, "--ntasks 0: expected 1 or more");
  refused({"run", m, "--slurm", "--steps", "10"}, "--steps");
  refused({"sweep", m, "--alpha", "1.5", "--fc", "0.3,0.5", "--slurm", "--jobs", "2"},
          "--cpus-per-task sets its threads");
  refused({"sweep", m, "--alpha", "1.5", "--fc", "0.3", "--slurm", "--sbatch-arg", "mem=1G"},
          "expected one sbatch option");
  refused({"sweep", m, "--alpha", "1.5", "--fc", "0.3", "--slurm", "--status"}, "separate steps");
  refused({"sweep", "--gather"}, "needs a manifest, --alpha and --fc");
}
