// What one run is and what it has found so far, in one value: the row of `chute ls`, of
// `chute ls --json` and of the report's index (cli/report_*.cpp). Its results come from the
// run's verified profile file, read the way `chute campaign status` reads a point's, so
// the index, the campaign table and the listing never disagree about a run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "experiments/observables.hpp"
#include "storage/run_status.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

// A run's results from its profile file: the last sample's segregation index (normalized
// to +1 at the start of flow, as the paper's Fig. 3, and raw 2 (COM_c - COM_f) / H) and,
// from the file's summary once the run has finished, whether the flow was steady over the
// averaging window, the bursts found, the flow height H of the window average and the
// index's mean over the window's samples (normalized and raw), with that mean's standard
// error from 5 batches of the window's samples (experiments/batch_error.hpp). NaN / "-"
// where the file holds none yet.
struct RunResults {
  double index_final = experiments::kNaN;
  double index_final_raw = experiments::kNaN;
  double index_window_mean = experiments::kNaN;
  double index_window_mean_raw = experiments::kNaN;
  double index_window_error = experiments::kNaN;
  double index_window_error_raw = experiments::kNaN;
  std::string steady = "-";           // yes, no, -
  std::optional<std::size_t> bursts;  // from the summary: none before the run finished
  double flow_height = experiments::kNaN;
};

// Reads `profiles` (checked against the SHA-256 the log `s` published last): series and
// summary only. Throws what the profile reader throws for a damaged or mismatched file.
RunResults read_run_results(const std::filesystem::path& profiles, const storage::RunStatus& s);

// finished, failed, stopped or unfinished: the latest outcome the log records.
std::string run_state(const storage::RunStatus& s);

struct RunSummary {
  std::string run_id;
  // finished, failed, stopped, unfinished, or damaged (then only run_id and damage are set)
  std::string state;
  std::string damage;
  std::uint64_t last_step = 0;
  double flow_time = experiments::kNaN;  // tau reached since the flow began; NaN before
  double duration = 0.0;                 // the manifest's run.duration, tau
  double dt = 0.0;
  double alpha = 0.0;
  double coarse_mass_fraction = 0.0;
  double angle_deg = 0.0;
  std::string preset;
  std::optional<storage::Forked> fork;
  std::optional<storage::Failed> failure;
  std::optional<storage::Stopped> stop;
  std::int64_t created_ns = 0;     // wall time of the first event (informational)
  std::int64_t last_event_ns = 0;  // and of the latest
  std::size_t checkpoints = 0;
  std::string latest_digest;  // the state digest at last_step, if recorded
  RunResults results;
  std::string results_error;  // why the profile file could not be read ("" if it could)
};

// Which runs' profile files summarize_run opens: `chute ls` prints only a finished run's
// steady flag, its --json and the report every result so far.
enum class ReadResults { of_finished_runs, of_every_run };

// The summary of run `id`.
RunSummary summarize_run(const storage::RunStore& store, const std::string& id, ReadResults which);

}  // namespace chute::provenance
