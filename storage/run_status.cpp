#include "storage/run_status.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "storage/errors.hpp"
#include "storage/overloaded.hpp"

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

RunStatus fold(const std::vector<Event>& events) {
  if (events.empty()) throw CorruptDataError("event log is empty: no RunCreated record");
  const auto* created = std::get_if<RunCreated>(&events.front().body);
  if (created == nullptr) {
    throw CorruptDataError("event log starts with " + std::string(event_kind(events.front().body)) +
                           ", expected run-created");
  }
  RunStatus status;
  status.run_id = created->run_id;
  status.manifest = created->manifest;

  // Insertion order within a step is kept, so the first digest seen is the reference.
  std::map<std::uint64_t, std::vector<std::string>> digests;
  auto record_digest = [&](std::uint64_t step, const std::string& digest) {
    auto& seen = digests[step];
    if (std::find(seen.begin(), seen.end(), digest) == seen.end()) seen.push_back(digest);
  };
  auto progress = [&](std::uint64_t step) {
    status.last_step = std::max(status.last_step, step);
    status.finished = false;
    status.finished_at.reset();
    status.failure.reset();
    status.stop.reset();
  };

  for (std::size_t i = 1; i < events.size(); ++i) {
    std::visit(Overloaded{
                   [&](const RunCreated&) {
                     throw CorruptDataError("event log has a second run-created record (#" +
                                            std::to_string(i) + ")");
                   },
                   [&](const Advanced& e) {
                     progress(e.to_step);
                     record_digest(e.to_step, e.digest);
                   },
                   [&](const Checkpointed& e) {
                     // A checkpoint is of a state already reached: not new progress, so it
                     // leaves a recorded outcome in place.
                     status.last_step = std::max(status.last_step, e.step);
                     record_digest(e.step, e.digest);
                     CheckpointRef ref{e.step, e.address, e.digest, e.profiles_sha256};
                     if (!e.profiles_sha256.empty()) status.profiles_sha256 = e.profiles_sha256;
                     if (!status.latest_checkpoint || e.step >= status.latest_checkpoint->step) {
                       status.latest_checkpoint = ref;
                     }
                     status.checkpoints.push_back(std::move(ref));
                   },
                   [&](const ProfilesWritten& e) {
                     if (!e.sha256.empty()) status.profiles_sha256 = e.sha256;
                     status.profiles.push_back(e);
                   },
                   [&](const Finished& e) {
                     status.last_step = std::max(status.last_step, e.step);
                     record_digest(e.step, e.digest);
                     status.finished = true;
                     status.finished_at = StepDigest{e.step, e.digest};
                     status.failure.reset();
                     status.stop.reset();
                   },
                   [&](const Failed& e) {
                     status.finished = false;
                     status.finished_at.reset();
                     status.failure = e;
                     status.stop.reset();
                   },
                   [&](const Forked& e) {
                     if (status.fork) {
                       throw CorruptDataError("event log has a second forked record (#" +
                                              std::to_string(i) + ")");
                     }
                     status.fork = e;
                   },
                   [&](const Sliced& e) { status.slices.push_back(e); },
                   [&](const FlowStarted& e) {
                     // Repeated by a start killed before its first checkpoint: same step.
                     if (status.flow_start_step && *status.flow_start_step != e.step) {
                       throw CorruptDataError("event log has flow-started records at steps " +
                                              std::to_string(*status.flow_start_step) + " and " +
                                              std::to_string(e.step) + " (#" + std::to_string(i) +
                                              ")");
                     }
                     status.flow_start_step = e.step;
                   },
                   [&](const Stopped& e) {
                     status.finished = false;
                     status.finished_at.reset();
                     status.failure.reset();
                     status.stop = e;
                   },
               },
               events[i].body);
  }

  for (const auto& [step, seen] : digests) {
    for (const auto& digest : seen) status.digests.push_back(StepDigest{step, digest});
    if (seen.size() > 1) status.conflicting_steps.push_back(step);
  }
  return status;
}

}  // namespace chute::storage
