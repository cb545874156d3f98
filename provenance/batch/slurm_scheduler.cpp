#include "provenance/batch/slurm_scheduler.hpp"

#include <charconv>
#include <sstream>
#include <stdexcept>

#include "provenance/batch/captured_command.hpp"
#include "provenance/batch/slurm_batch.hpp"

namespace chute::provenance {
namespace {

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::string slurm_missing() {
  std::string missing;
  for (const char* tool : {"sbatch", "squeue"})
    if (!in_path(tool)) missing += std::string(missing.empty() ? "" : ", ") + tool;
  return missing;
}

std::string submit_array(const std::filesystem::path& script,
                         const std::vector<std::size_t>& tasks) {
  const CapturedOutput r =
      run_captured({"sbatch", "--parsable", "--array=" + array_list(tasks), script.string()});
  if (r.status != 0)
    throw std::runtime_error("sbatch refused " + script.string() + " (exit " +
                             std::to_string(r.status) + "): " + trimmed(r.err + r.out));
  // --parsable prints "jobid" or "jobid;cluster".
  std::string id = trimmed(r.out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch answered \"" + trimmed(r.out) + "\", not a job id");
  return id;
}

std::vector<TaskState> query_tasks(const std::vector<std::string>& job_ids) {
  std::vector<TaskState> out;
  for (const auto& job : job_ids) {
    // -r: one line per array task, pending ones too; -t all: ended ones slurmctld still keeps.
    const CapturedOutput r =
        run_captured({"squeue", "-h", "-r", "-t", "all", "-j", job, "-o", "%F|%K|%T|%r"});
    if (r.status != 0) {
      // A job slurmctld has purged is "Invalid job id"; anything else means no answer.
      if (r.err.find("Invalid job id") != std::string::npos) continue;
      throw std::runtime_error("squeue cannot say what became of job " + job + ": " +
                               trimmed(r.err + r.out));
    }
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      std::vector<std::string> f;
      std::stringstream cells(trimmed(line));
      for (std::string c; std::getline(cells, c, '|');) f.push_back(c);
      if (f.size() < 3) continue;
      TaskState t;
      t.job_id = f[0];
      const auto [end, ec] = std::from_chars(f[1].data(), f[1].data() + f[1].size(), t.task);
      if (ec != std::errc() || end != f[1].data() + f[1].size()) continue;  // not an array task
      t.state = f[2];
      if (f.size() > 3 && f[3] != "None") t.reason = f[3];
      out.push_back(std::move(t));
    }
  }
  return out;
}

bool is_active_state(const std::string& state) {
  for (const char* s : {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "REQUEUED",
                        "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SUSPENDED", "SIGNALING",
                        "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"})
    if (state == s) return true;
  return false;
}

}  // namespace chute::provenance
