// A predictability ensemble (`chute ensemble RUN@STEP --members M --perturbation EPS`,
// issue 27): M exact forks of one checkpoint. Member 0 changes nothing and must reproduce
// the parent's bits (checked at every step both recorded); member K >= 1 carries the
// velocity perturbation of relative size EPS keyed by K (fork.hpp). Each member is a run
// of the store with its own id, so each reproduces by its hash.
//
// The analysis: member 0 against the parent; per member the start of its first burst
// after the fork (the burst catalogue with the run's own thresholds); and how each member
// diverges from member 0, at the checkpoints they share: the RMS displacement of the
// mobile particles (minimum image in the periodic x and y) and the relative difference of
// the kinetic energy.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "provenance/run/fork.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct EnsembleRequest {
  std::string parent_run;  // full id
  std::uint64_t parent_step = 0;
  std::size_t members = 8;
  double eps = 1e-6;
  std::optional<double> until;  // run.duration of every member; default the parent's
  std::optional<double> checkpoint_every;  // the members' checkpoint interval (finer: a
                                           // finer divergence curve); default the parent's
};

// The members' fork requests and plans (their run ids), member 0 first.
std::vector<ForkRequest> ensemble_requests(const EnsembleRequest& r);

struct MemberReport {
  std::size_t member = 0;
  std::string run_id;
  bool finished = false;
  double next_burst_start = std::numeric_limits<double>::quiet_NaN();  // after the fork
  std::vector<double> time;              // flow times of the checkpoints shared with member 0
  std::vector<double> rms_displacement;  // d, at those checkpoints
  std::vector<double> energy_time;        // the kinetic-energy samples after the fork
  std::vector<double> energy_difference;  // |KE_K - KE_0| / KE_0 at those samples
};

struct EnsembleReport {
  double fork_time = 0.0;
  std::size_t member0_common_steps = 0;  // steps where the parent and member 0 both recorded
  std::size_t member0_mismatches = 0;
  double parent_next_burst_start = std::numeric_limits<double>::quiet_NaN();
  std::vector<MemberReport> members;
};

EnsembleReport analyse_ensemble(const storage::RunStore& store, const EnsembleRequest& r,
                                const std::vector<std::string>& member_ids);

}  // namespace chute::provenance
