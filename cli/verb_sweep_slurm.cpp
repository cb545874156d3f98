// Submitting batches of runs to Slurm and reporting on them (cli/slurm_cli.hpp). The job
// script and the point files live in the store (provenance/batch/slurm_batch.hpp), so what was
// sent can be read, and resubmitted, without Chute.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/json_text.hpp"
#include "cli/slurm_cli.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/batch/slurm_scheduler.hpp"
#include "provenance/batch/slurm_status.hpp"

namespace chute::cli {

namespace {

void print_points(const std::vector<provenance::PointStatus>& points) {
  std::printf("%8s %8s  %-12s  %-13s %-14s %-24s %s\n", "alpha", "f_c", "run", "state", "task",
              "scheduler", "detail");
  for (const auto& s : points)
    std::printf(
        "%8s %8s  %-12s  %-13s %-14s %-24s %s\n", provenance::format_float(s.point.alpha).c_str(),
        provenance::format_float(s.point.coarse_mass_fraction).c_str(),
        s.point.run_id.substr(0, 12).c_str(), s.state.c_str(),
        s.task.empty() ? "-" : s.task.c_str(), s.scheduler.empty() ? "-" : s.scheduler.c_str(),
        s.detail.empty() ? "-" : s.detail.c_str());
}

}  // namespace

void add_slurm_options(CLI::App* cmd, SlurmCliOptions& o) {
  cmd->add_flag("--slurm", o.slurm,
                "Submit to Slurm as a job array (script in STORE/slurm/) instead of running here");
  cmd->add_option("--partition", o.request.partition, "Slurm partition (--slurm)");
  cmd->add_option("--time", o.request.time,
                  "Time limit of each task, e.g. 24:00:00 (--slurm); a longer run is stopped "
                  "with a checkpoint and requeued");
  cmd->add_option("--cpus-per-task", o.request.cpus_per_task,
                  "Cores per task, the run's OpenMP threads (--slurm; default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ntasks", o.request.ntasks,
                  "MPI ranks per point, started by srun --mpi=pmix (--slurm; default 1: one "
                  "process); each rank runs --cpus-per-task threads");
  cmd->add_option("--stop-before", o.request.stop_before_s,
                  "Seconds before the time limit at which Slurm sends SIGTERM (--slurm; "
                  "default 120)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sbatch-arg", o.request.sbatch_args,
                  "Extra sbatch option for the script, e.g. --sbatch-arg=--mem=4G (repeatable)")
      ->allow_extra_args(false);
}

int submit_batch(const storage::RunStore& store, const provenance::Batch& batch,
                 const provenance::SlurmRequest& request) {
  const auto chute = std::filesystem::read_symlink("/proc/self/exe");
  // Everything is checked before the store is touched.
  const std::string script = provenance::job_script(batch, request, chute, store.root());
  if (const std::string missing = provenance::slurm_missing(); !missing.empty())
    throw std::runtime_error("--slurm needs the Slurm commands, but " + missing +
                             " is not in PATH");
  const auto before = provenance::batch_status(store, batch);
  std::vector<std::size_t> tasks;
  for (const auto& s : before)
    if (s.state != "finished" && !s.active) tasks.push_back(s.point.index);
  if (tasks.empty()) {
    print_points(before);
    std::printf("nothing to submit: every point is finished or queued (batch %s)\n",
                batch.directory.c_str());
    return 0;
  }
  provenance::write_batch(batch, script);
  const std::string job = provenance::submit_array(batch.directory / "job.sh", tasks);
  provenance::record_submission(batch, {job, tasks});
  std::printf("submitted job %s: %zu of %zu points as array tasks %s\n", job.c_str(), tasks.size(),
              batch.points.size(), provenance::array_list(tasks).c_str());
  std::printf("script %s\n", (batch.directory / "job.sh").c_str());
  for (const auto& s : before) {
    const bool sent = std::find(tasks.begin(), tasks.end(), s.point.index) != tasks.end();
    std::printf("point %zu alpha=%s f_c=%s run %s %s\n", s.point.index,
                provenance::format_float(s.point.alpha).c_str(),
                provenance::format_float(s.point.coarse_mass_fraction).c_str(),
                s.point.run_id.c_str(),
                sent ? ("submitted as " + job + "_" + std::to_string(s.point.index)).c_str()
                     : (s.state + (s.task.empty() ? "" : " as " + s.task)).c_str());
  }
  std::fflush(stdout);
  return 0;
}

namespace {

std::string point_json(const provenance::PointStatus& s) {
  return JsonObject()
      .count("task_index", s.point.index)
      .number("alpha", s.point.alpha)
      .number("coarse_mass_fraction", s.point.coarse_mass_fraction)
      .text("run_id", s.point.run_id)
      .text("state", s.state)
      .text("task", s.task)
      .text("scheduler", s.scheduler)
      .text("detail", s.detail)
      .flag("active", s.active)
      .str();
}

}  // namespace

int print_batch_status(const storage::RunStore& store,
                       const std::vector<provenance::Batch>& batches, bool json) {
  if (json) {
    JsonArray out(",\n ");
    for (const auto& b : batches) {
      const auto points = provenance::batch_status(store, b, /*need_scheduler=*/false);
      std::size_t finished = 0;
      for (const auto& p : points) finished += p.state == "finished" ? 1 : 0;
      out.add(JsonObject()
                  .text("batch", b.name)
                  .text("directory", b.directory.string())
                  .count("finished", finished)
                  .count("points_total", points.size())
                  .raw("points", json_array(points, point_json))
                  .str());
    }
    std::printf("%s\n", out.str().c_str());
    return 0;
  }
  if (batches.empty()) std::printf("no Slurm batch in store %s\n", store.root().c_str());
  for (const auto& b : batches) {
    const auto points = provenance::batch_status(store, b, /*need_scheduler=*/false);
    std::size_t finished = 0;
    for (const auto& p : points) finished += p.state == "finished" ? 1 : 0;
    std::printf("batch %s: %zu of %zu finished (%s)\n", b.name.c_str(), finished, points.size(),
                b.directory.c_str());
    print_points(points);
  }
  return 0;
}

}  // namespace chute::cli
