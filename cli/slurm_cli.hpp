// The Slurm side of `chute sweep` and `chute run` (cli/verb_sweep_slurm.cpp): the options
// that describe the job, submitting a batch, and printing what became of its points.
#pragma once

#include <CLI/CLI.hpp>
#include <vector>

#include "provenance/batch/slurm_batch.hpp"
#include "storage/run_store.hpp"

namespace chute::cli {

struct SlurmCliOptions {
  bool slurm = false;
  provenance::SlurmRequest request;
};

// --slurm, --partition, --time, --cpus-per-task, --ntasks, --stop-before, --sbatch-arg.
void add_slurm_options(CLI::App* cmd, SlurmCliOptions& o);

// Writes the batch's job script and point manifests into the store and submits, with sbatch,
// the points that are neither finished nor queued; prints the job id and each point's run
// id and state. Returns the exit code.
int submit_batch(const storage::RunStore& store, const provenance::Batch& batch,
                 const provenance::SlurmRequest& request);

// Prints the state of every point of these batches (store and scheduler). Returns 0.
int print_batch_status(const storage::RunStore& store,
                       const std::vector<provenance::Batch>& batches, bool json = false);

}  // namespace chute::cli
