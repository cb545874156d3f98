// Parameter sweeps over alpha and f_c (`chute sweep`): one run per point, executed as
// `chute run` child processes (child_processes.hpp), with points already finished in the
// store skipped and unfinished ones resumed, so repeating a sweep completes it and then
// does nothing. On a cluster the same points go to Slurm as a job array instead
// (slurm_batch.hpp, `chute sweep --slurm`); read_results() gathers them afterwards.
//
// A point's manifest is the sweep manifest's TOML with particles.alpha and
// particles.coarse_mass_fraction replaced, read again from the top, so a preset whose box
// depends on alpha (paper) resolves for each point's alpha. Every point is validated
// before any run starts.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "experiments/observables.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

// A comma-separated list of values and ranges START:STOP:STEP (STOP included when it is
// reached to within 1e-9 steps), e.g. "2,4" or "0.1:0.9:0.1". Values are rounded to 12
// significant digits so 0.1 + 2 * 0.1 is the 0.3 a user would type. std::invalid_argument
// naming `option` and the text otherwise.
std::vector<double> parse_sweep_values(const std::string& text, const std::string& option);

struct SweepPoint {
  double alpha = 0.0;
  double coarse_mass_fraction = 0.0;
  Manifest manifest;
  std::string run_id;
};

// The points of the grid alphas x fcs, in that order. ManifestError naming the manifest
// file, the point and the problem (e.g. a box smaller than the minimum side for that
// alpha) for the first point that does not validate.
std::vector<SweepPoint> plan_sweep(const std::filesystem::path& manifest_file,
                                   const std::vector<double>& alphas,
                                   const std::vector<double>& fcs);

// stopped: a stop was requested (wall-time budget, Ctrl-C) and the run wrote a checkpoint
// and exited; not_started: the stop came before its turn. Both continue next time.
enum class PointOutcome { done_before, ran, resumed, failed, stopped, not_started };

struct SweepRow {
  double alpha = 0.0;
  double coarse_mass_fraction = 0.0;
  std::string run_id;
  PointOutcome outcome = PointOutcome::failed;
  int exit_code = 0;
  bool finished = false;                         // the run is finished in the store now
  double segregation_final = experiments::kNaN;  // raw index of the last profile sample
  double flow_height = experiments::kNaN;        // H of the end-of-run average
  std::string log_tail;                          // of a failed child
};

struct SweepOptions {
  std::filesystem::path executable;  // the chute binary
  std::size_t jobs = 1;              // concurrent children
  int threads = 0;                   // --threads for each child; 0: leave its default
  std::function<void(const std::string&)> notice;
  // Polled while the children run: true stops them (run_children's `stop`).
  std::function<bool()> stop;
  // When > 0: every this many seconds, a notice per running point with the last line its
  // run printed (its progress: phase, percentage, steps/s, ETA).
  double progress_every = 0.0;
};

// Runs what is not finished and reports every point.
std::vector<SweepRow> run_sweep(const storage::RunStore& store,
                                const std::vector<SweepPoint>& points, const SweepOptions& options);

// Fills row.finished and, for a finished run, its results from the store (a sweep run
// elsewhere, e.g. on Slurm, is gathered this way).
void read_results(const storage::RunStore& store, SweepRow& row);

const char* outcome_name(PointOutcome o);

}  // namespace chute::provenance
