// Forking a run: a new run that continues one of its parent's checkpoints with changed
// parameters (`chute fork RUN@STEP --set key=value`).
//
// What may change: contact.*, run.angle_deg, run.duration, run.checkpoint_every, output.*
// and run.dt (made smaller). What may not: particles.* and geometry.* (the parent's state
// fixes the particles and the box), initial.* and run.settle_* (they describe how the parent
// began, which a fork does not repeat). A --set of any fixed key is refused by name, even to
// its current value.
//
// A smaller run.dt (a stiffer contact needs one) renumbers the child's steps rather than
// inventing a piecewise clock. Every run counts flow time as (step - flow_start) * dt; the
// child keeps the parent's flow start F and counts in its own dt, so the parent's state at
// step s (flow time t_fork = (s - F) dt_parent) is the child's state at step
// start_step = F + t_fork / dt_child, recorded in the child's canonical [fork] part. From
// there t = (step - F) dt_child = t_fork + (step - start_step) dt_child: every time the child
// reports (samples, checkpoints, run.duration, flow times of ls, replay and diff) continues
// the parent's flow time. t_fork must be a whole number of the new steps (within 1e-6 of
// one; e.g. dt 1.5e-4 -> 5e-5 always is), and dt may only shrink, so the child's step
// numbers stay above the parent's and its profile file's steps increase. The child's log
// holds the parent's checkpoint at parent_step (its fork start, as for any fork), then the
// same state renumbered, a checkpoint object of its own at start_step, from which it runs.
//
// A fork keeps its parent's flow start: its flow time continues the parent's, and
// run.duration still counts from the flow start (a fork at flow time 5 of a run with
// duration 10 flows 5 more unless it sets run.duration). Its profile file starts with the
// parent's samples up to the fork step when the parent is in the store and the profile
// grid is unchanged, so time series and the normalized segregation index continue too.
//
// The fork's id hashes its canonical text, which records the parent id, step, checkpoint
// address and the changed keys ([fork] part, canonical.hpp); the note does not enter it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/state.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/events.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct ForkRequest {
  std::string parent_run;  // full run id
  std::uint64_t parent_step = 0;
  std::vector<std::string> assignments;  // "section.key=value", applied in order
  std::string note;
  std::optional<ForkOrigin::Perturbation> perturbation;  // an ensemble member's
};

struct ForkPlan {
  Manifest manifest;  // the child's
  ForkOrigin origin;
  std::string canonical;
  std::string run_id;
};

// Checks the request against the parent and builds the child's record. Throws
// ManifestError naming the key for a refused or invalid change, std::runtime_error when
// STEP is not one of the parent's checkpoints (listing them) or the child would end at or
// before the fork step. Reads the store only.
ForkPlan plan_fork(const storage::RunStore& store, const ForkRequest& request,
                   const BuildInfo& code = build_info());

// A perturbed fork (`chute fork --perturb EPS --member K`, a member of a predictability
// ensemble) starts from its parent's state with every mobile particle's velocity scaled by
// 1 + EPS xi, xi uniform in [-1, 1) from the counter-based RNG keyed by (K, particle id,
// Purpose::perturbation): the same perturbation for the same member on every machine,
// recorded in the child's canonical [fork] part (perturbation, perturbation_member), so a
// member reproduces by its hash. Its log records the parent's checkpoint as its start, as
// any fork's does; the perturbation is applied wherever the child continues from that
// state (its start, a resume or a profile rebuild from it, a replay), before the first
// step. A plain fork with no change at all (member 0) reproduces its parent's bits.
//
// Applies `origin`'s perturbation to `state` if `address` is the fork's start object (the
// parent's checkpoint); anything else (a checkpoint of the child's own) is left as it is.
void apply_fork_start(const ForkOrigin& origin, const std::string& address, core::State& state);

// The checkpoints a run continues from (replay, a profile rebuild, the burst catalogue's
// "checkpoint before"): all of its own; for a fork to a smaller dt, those from its
// start_step on, not its parent's start checkpoint, whose step is in the parent's dt.
std::vector<storage::CheckpointRef> own_checkpoints(const storage::RunStatus& status,
                                                    const std::optional<ForkOrigin>& fork);

// The child's start step for a fork at parent step `step` that changes dt from parent_dt
// to child_dt (see above), or nullopt at the flow start (t = 0 is step F in either clock).
// ManifestError naming run.dt for a larger dt or a fork time that is not a whole number of
// the new steps.
std::optional<std::uint64_t> renumbered_start(double parent_dt, double child_dt,
                                              std::uint64_t flow_start, std::uint64_t step);

// Creates the fork and runs it. If the fork exists already it is continued (or reported
// finished), so repeating an interrupted `chute fork` completes it.
RunResult fork_run(storage::RunStore& store, const ForkRequest& request,
                   const DriverOptions& options = {});

// The Forked record of an origin: the changed keys as TOML lines "key = value".
storage::Forked forked_event(const ForkOrigin& origin, const std::string& note);

// Throws if the parent is in the store and recorded a different digest at the fork step
// than `digest`, the digest of the state read from the checkpoint object.
void verify_fork_start(const storage::RunStore& store, const ForkOrigin& origin,
                       const std::string& digest);

// Writes the fork's first profile file (see above) at `child_profiles`.
void seed_fork_profiles(const storage::RunStore& store, const ForkOrigin& origin,
                        const std::filesystem::path& child_profiles,
                        const storage::ProfilesMeta& child_meta);

}  // namespace chute::provenance
