// Replaying a time window of a recorded run with finer output (`chute replay`): restore
// the nearest stored checkpoint at or before the window's start, re-simulate to its end,
// and sample profiles and kinetic energy every `every` (and optionally OVITO snapshots),
// verifying each digest the run recorded on the way. The samples go to their own HDF5
// file, runs/<id>/slices/<from_step>-<to_step>.h5 (the run's profile layout, the run's
// grid), recorded by a Sliced event; the run's own records are not touched.
//
// Samples fall at the nominal times k * every (provenance/run/run_schedule.hpp), which include
// the run's own sample times when `every` divides the run's intervals, so at the shared
// steps a slice's samples are bit for bit the run's (same state, same code, same time). The slice
// file is written under a temporary name and renamed when complete, before the Sliced event: an
// interrupted replay leaves no slice, and repeating it does the work again. A window already sliced
// is reported, not redone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "experiments/observables.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct ReplayRequest {
  std::string run_id;
  double from_time = 0.0;  // flow times
  double to_time = 0.0;
  // Sample interval (time units); default: a tenth of the run's kinetic-energy interval.
  std::optional<double> every;
  bool snapshots = false;  // an OVITO snapshot at every sample, in the manifest's format
};

struct ReplayResult {
  std::uint64_t from_step = 0, to_step = 0;
  std::uint64_t start_checkpoint_step = 0;
  std::uint64_t every_steps = 0;  // the interval, rounded to steps (for messages)
  std::string file;               // the slice, relative to the run directory
  std::size_t verified_digests = 0;
  std::size_t profile_samples = 0, energy_samples = 0, snapshots = 0;
  bool already_recorded = false;
};

struct ReplayCallbacks {
  std::function<void(const ProgressInfo&)> progress;
  std::function<void(const std::string&)> notice;
};

// Throws for a window outside the run's recorded steps, before a fork's start, without a
// stored checkpoint before it, or when a recorded digest is not reproduced (naming the
// step and both digests); then nothing is recorded.
ReplayResult replay_window(storage::RunStore& store, const ReplayRequest& request,
                           const ReplayCallbacks& callbacks = {});

// The run's bursts as `chute bursts` lists them: its burst catalogue with the run's own
// thresholds (provenance/run/run_bursts.hpp).
std::vector<experiments::Burst> run_bursts(const storage::RunStore& store,
                                           const std::string& run_id);

// The window around a burst: its extent widened by `margin` on both sides (default: half
// its duration), never before t = 0.
std::pair<double, double> burst_window(const experiments::Burst& burst,
                                       std::optional<double> margin = std::nullopt);

}  // namespace chute::provenance
