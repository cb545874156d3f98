// Talking to Slurm through its commands: sbatch to submit, squeue to ask what became of a
// job's tasks. No accounting is assumed (sacct needs slurmdbd, which many clusters and the
// test cluster lack): slurmctld knows a job until MinJobAge after it ends, and beyond
// that the store's own records (finished, failed, stopped) say what happened.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace chute::provenance {

// Empty if sbatch and squeue are in PATH, else what is missing.
std::string slurm_missing();

// Submits `script` as a job array of these task ids; returns the job id. std::runtime_error
// with sbatch's own message if it refuses.
std::string submit_array(const std::filesystem::path& script,
                         const std::vector<std::size_t>& tasks);

struct TaskState {
  std::string job_id;  // the array's job id
  std::size_t task = 0;
  std::string state;   // PENDING, RUNNING, COMPLETED, CANCELLED, TIMEOUT, FAILED, ...
  std::string reason;  // squeue's reason (for a pending task: Priority, BeginTime, ...)
};

// squeue's view of the tasks of these jobs, those slurmctld still knows. std::runtime_error
// only if squeue itself cannot be asked (no controller); a job it has forgotten is absent.
std::vector<TaskState> query_tasks(const std::vector<std::string>& job_ids);

// States after which the task may still run: not to be submitted a second time.
bool is_active_state(const std::string& state);

}  // namespace chute::provenance
