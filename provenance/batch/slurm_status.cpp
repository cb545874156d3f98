#include "provenance/batch/slurm_status.hpp"

#include <map>

#include "provenance/batch/slurm_scheduler.hpp"

namespace chute::provenance {

std::vector<PointStatus> batch_status(const storage::RunStore& store, const Batch& batch,
                                      bool need_scheduler) {
  // The latest submission of each point.
  std::map<std::size_t, std::string> latest_job;
  const auto submissions = read_submissions(batch);
  for (const auto& s : submissions)
    for (std::size_t t : s.tasks) latest_job[t] = s.job_id;

  // Only points that are not finished need the scheduler's word.
  std::vector<std::string> ask;
  for (const auto& p : batch.points) {
    const auto it = latest_job.find(p.index);
    if (it == latest_job.end()) continue;
    if (store.has_run(p.run_id) && store.status(p.run_id).finished) continue;
    bool seen = false;
    for (const auto& j : ask) seen = seen || j == it->second;
    if (!seen) ask.push_back(it->second);
  }
  std::map<std::pair<std::string, std::size_t>, TaskState> tasks;
  std::string unknown;  // why the scheduler could not be asked
  if (!ask.empty()) {
    try {
      for (auto& t : query_tasks(ask)) tasks[{t.job_id, t.task}] = t;
    } catch (const std::runtime_error& e) {
      if (need_scheduler) throw;
      unknown = e.what();
    }
  }

  std::vector<PointStatus> out;
  for (const auto& p : batch.points) {
    PointStatus s;
    s.point = p;
    const TaskState* task = nullptr;
    if (const auto it = latest_job.find(p.index); it != latest_job.end()) {
      s.task = it->second + "_" + std::to_string(p.index);
      if (!unknown.empty()) s.scheduler = "unknown: " + unknown;
      if (const auto t = tasks.find({it->second, p.index}); t != tasks.end()) {
        task = &t->second;
        s.scheduler = task->state + (task->reason.empty() ? "" : " (" + task->reason + ")");
        s.active = is_active_state(task->state);
      }
    }
    const bool has_run = store.has_run(p.run_id);
    const auto run = has_run ? std::optional(store.status(p.run_id)) : std::nullopt;
    if (run) s.detail = "step " + std::to_string(run->last_step);
    if (run && run->stop && !run->finished) s.detail += ", stopped by " + run->stop->reason;
    if (run && run->finished) {
      s.state = "finished";
      s.active = false;
      if (!unknown.empty()) s.scheduler.clear();  // not asked: the store's word is final
    } else if (s.active) {
      s.state = task->state == "RUNNING" || task->state == "COMPLETING" ? "running" : "pending";
    } else if (run && run->stop) {
      s.state = "stopped";
    } else if (run && run->failure) {
      s.state = "failed";
      s.detail += ": " + run->failure->reason;
    } else if (task && task->state == "CANCELLED") {
      s.state = "cancelled";
    } else if (task && task->state == "TIMEOUT") {
      s.state = "timed out";
    } else if (task && task->state != "COMPLETED") {
      s.state = "failed";
      s.detail += std::string(s.detail.empty() ? "" : ", ") + "task " + task->state;
    } else if (run) {
      s.state = "unfinished";
    } else {
      s.state = s.task.empty() ? "not submitted" : "not started";
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace chute::provenance
