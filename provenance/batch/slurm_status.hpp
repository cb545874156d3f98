// What became of each point of a Slurm batch, from the store (finished, failed, stopped,
// how far it got) and from the scheduler (pending, running, or how the task ended).
#pragma once

#include <string>
#include <vector>

#include "provenance/batch/slurm_batch.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct PointStatus {
  BatchPoint point;
  // finished, running, pending, stopped, failed, cancelled, timed out, unfinished,
  // not submitted
  std::string state;
  std::string task;       // "<job>_<index>" of its latest submission, or ""
  std::string scheduler;  // squeue's state (and reason) of that task, "" if forgotten
  std::string detail;     // the step reached, a stop's signal, a failure's reason
  bool active = false;    // queued or running now: not to be submitted again
};

// If the scheduler cannot be asked while some point has been submitted and is not
// finished: std::runtime_error when `need_scheduler` (submitting on a guess could send a
// queued point twice), else those points show the store's state and the scheduler column
// says why it is unknown (`--status` from a machine without Slurm).
std::vector<PointStatus> batch_status(const storage::RunStore& store, const Batch& batch,
                                      bool need_scheduler = true);

}  // namespace chute::provenance
