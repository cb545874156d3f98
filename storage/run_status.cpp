#include "storage/run_status.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "storage/errors.hpp"

namespace chute::storage {
std::optional<CheckpointRef> RunStatus::checkpoint_at_or_before(std::uint64_t step) const {
  std::optional<CheckpointRef> best;
  for (const auto& c : checkpoints) {
    if (c.step <= step && (!best || c.step >= best->step)) best = c;
  }
  return best;
}

std::optional<std::string> RunStatus::digest_at(std::uint64_t step) const {
  auto it = std::lower_bound(digests.begin(), digests.end(), step,
                             [](const StepDigest& d, std::uint64_t s) { return d.step < s; });
  if (it == digests.end() || it->step != step) return std::nullopt;
  return it->digest;
}

namespace {

// Applies a log's events in order to a RunStatus: one handler per kind of event.
class StatusFold {
 public:
  explicit StatusFold(const RunCreated& created) {
    status_.run_id = created.run_id;
    status_.manifest = created.manifest;
  }

  void apply(const Event& event, std::size_t index) {
    index_ = index;
    std::visit(*this, event.body);
  }

  void operator()(const RunCreated&) const {
    throw CorruptDataError("event log has a second run-created record (#" + std::to_string(index_) +
                           ")");
  }
  void operator()(const Advanced& e) {
    progress(e.to_step);
    record_digest(e.to_step, e.digest);
  }
  void operator()(const Checkpointed& e) {
    // A checkpoint is of a state already reached: not new progress, so it leaves a
    // recorded outcome in place.
    status_.last_step = std::max(status_.last_step, e.step);
    record_digest(e.step, e.digest);
    CheckpointRef ref{e.step, e.address, e.digest, e.profiles_sha256};
    if (!e.profiles_sha256.empty()) status_.profiles_sha256 = e.profiles_sha256;
    if (!status_.latest_checkpoint || e.step >= status_.latest_checkpoint->step)
      status_.latest_checkpoint = ref;
    status_.checkpoints.push_back(std::move(ref));
  }
  void operator()(const ProfilesWritten& e) {
    require_inside_run(e.file, "profiles-written", "");
    if (!e.sha256.empty()) status_.profiles_sha256 = e.sha256;
    status_.profiles.push_back(e);
  }
  void operator()(const Finished& e) {
    status_.last_step = std::max(status_.last_step, e.step);
    record_digest(e.step, e.digest);
    status_.finished = true;
    status_.finished_at = StepDigest{e.step, e.digest};
    status_.failure.reset();
    status_.stop.reset();
  }
  void operator()(const Failed& e) {
    status_.finished = false;
    status_.finished_at.reset();
    status_.failure = e;
    status_.stop.reset();
  }
  void operator()(const Forked& e) {
    if (status_.fork)
      throw CorruptDataError("event log has a second forked record (#" + std::to_string(index_) +
                             ")");
    status_.fork = e;
  }
  void operator()(const Sliced& e) {
    require_inside_run(e.output_file, "sliced", "slices/");
    status_.slices.push_back(e);
  }

  // A file a record names is read (plot, export, reproduce) as run folder / name: it must
  // name a file inside the run's folder (under `under`), never "../x" or "/x", whatever an
  // imported log says (issue 28).
  void require_inside_run(const std::string& name, const char* kind, const std::string& under) const {
    const std::filesystem::path p(name);
    bool inside = !name.empty() && p.is_relative() && name.starts_with(under) &&
                  name.find('\0') == std::string::npos && name.find('\\') == std::string::npos;
    for (const auto& part : p) inside = inside && part != ".." && part != "." && !part.empty();
    if (!inside)
      throw CorruptDataError("event log has a " + std::string(kind) + " record (#" +
                             std::to_string(index_) + ") naming \"" + name.substr(0, 200) +
                             "\", not a file " + (under.empty() ? "in" : "under " + under + " of") +
                             " the run's folder");
  }
  void operator()(const FlowStarted& e) {
    // Repeated by a start killed before its first checkpoint: same step.
    if (status_.flow_start_step && *status_.flow_start_step != e.step)
      throw CorruptDataError("event log has flow-started records at steps " +
                             std::to_string(*status_.flow_start_step) + " and " +
                             std::to_string(e.step) + " (#" + std::to_string(index_) + ")");
    status_.flow_start_step = e.step;
  }
  void operator()(const Stopped& e) {
    status_.finished = false;
    status_.finished_at.reset();
    status_.failure.reset();
    status_.stop = e;
  }

  RunStatus result() && {
    for (const auto& [step, seen] : digests_) {
      for (const auto& digest : seen) status_.digests.push_back(StepDigest{step, digest});
      if (seen.size() > 1) status_.conflicting_steps.push_back(step);
    }
    return std::move(status_);
  }

 private:
  // Insertion order within a step is kept, so the first digest seen is the reference.
  void record_digest(std::uint64_t step, const std::string& digest) {
    auto& seen = digests_[step];
    if (std::find(seen.begin(), seen.end(), digest) == seen.end()) seen.push_back(digest);
  }
  // New progress clears the outcome: a run resumed after finishing or failing is running.
  void progress(std::uint64_t step) {
    status_.last_step = std::max(status_.last_step, step);
    status_.finished = false;
    status_.finished_at.reset();
    status_.failure.reset();
    status_.stop.reset();
  }

  RunStatus status_;
  std::map<std::uint64_t, std::vector<std::string>> digests_;
  std::size_t index_ = 0;  // of the event being applied, for messages
};

}  // namespace

RunStatus fold(const std::vector<Event>& events) {
  if (events.empty()) throw CorruptDataError("event log is empty: no RunCreated record");
  const auto* created = std::get_if<RunCreated>(&events.front().body);
  if (created == nullptr) {
    throw CorruptDataError("event log starts with " + std::string(event_kind(events.front().body)) +
                           ", expected run-created");
  }
  StatusFold folder(*created);
  for (std::size_t i = 1; i < events.size(); ++i) folder.apply(events[i], i);
  return std::move(folder).result();
}

}  // namespace chute::storage
