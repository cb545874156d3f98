// A batch of runs for Slurm: the folder <store>/slurm/<name>/ that `chute sweep --slurm`
// and `chute run --slurm` write, holding everything a user needs to read or resubmit it:
//
//   job.sh           the job-array script (task K runs point K; see job_script())
//   points.tsv       index, alpha, f_c, run id and manifest of every point
//   points/K.toml    point K's manifest, as `chute run` reads it
//   jobs/<job id>    one file per submission: the array indices it asked for
//   logs/<job>_<task>.out  what each task printed (appended across requeues)
//
// One file per submission (never an append to a shared file), so submissions from two
// login nodes of a cluster file system cannot interleave. The runs themselves live in the
// store as always; the batch only says which runs belong together and how they were sent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "storage/run_store.hpp"

namespace chute::provenance {

// What sbatch is asked for; empty/0 leaves Slurm's default.
struct SlurmRequest {
  std::string partition;
  std::string time;  // --time, in any format Slurm accepts (e.g. 24:00:00, 2-00:00:00)
  int cpus_per_task = 1;
  int ntasks = 1;
  // SIGTERM this many seconds before the time limit: enough to finish the current chunk of
  // steps and write a checkpoint (a paper-sized state takes seconds).
  int stop_before_s = 120;
  std::vector<std::string> sbatch_args;  // extra options, one #SBATCH line each
};

struct BatchPoint {
  std::size_t index = 0;  // the array task id
  double alpha = 0.0;
  double coarse_mass_fraction = 0.0;
  std::string run_id;
  std::string manifest;  // the point's manifest as TOML
};

struct Batch {
  std::string name;  // sweep-<12 hex> or run-<12 hex>
  std::filesystem::path directory;
  std::vector<BatchPoint> points;
};

struct Submission {
  std::string job_id;
  std::vector<std::size_t> tasks;
};

// The batch of these points in `store`: named by the hash of their run ids, so the same
// grid is the same batch and a repeated submission finds what the first one sent.
Batch make_batch(const storage::RunStore& store, const std::string& kind,
                 std::vector<BatchPoint> points);

// Every batch under <store>/slurm, by name; a folder without a readable points.tsv is
// reported as std::runtime_error naming the file.
std::vector<Batch> list_batches(const storage::RunStore& store);

// The job script. `chute` is the binary the tasks run (the submitting one: run ids include
// the code version, so a different binary would compute different ids and is refused by
// the task). Throws std::invalid_argument for a request Chute cannot honour.
std::string job_script(const Batch& batch, const SlurmRequest& request,
                       const std::filesystem::path& chute, const std::filesystem::path& store_root);

// Writes job.sh, points.tsv and points/*.toml (each atomically: a reader sees the old or
// the new file, never part of one), and creates jobs/ and logs/.
void write_batch(const Batch& batch, const std::string& script);

std::vector<Submission> read_submissions(const Batch& batch);
void record_submission(const Batch& batch, const Submission& submission);

// "0-3" style array lists: "0,2,5-7".
std::string array_list(const std::vector<std::size_t>& tasks);
// Inverse of array_list (also Slurm's "0-7%2" throttles, which are dropped); invalid_argument.
std::vector<std::size_t> parse_array_list(const std::string& text);

// Quotes text for a POSIX shell.
std::string shell_quote(const std::string& text);

}  // namespace chute::provenance
