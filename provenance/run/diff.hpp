// Comparing the time-averaged profiles of two runs (`chute diff`): the numbers come from
// experiments/profile_diff.hpp, the profiles from each run's profiles.h5.
//
// The average of a run is over the samples with T1 <= t <= T2 for --window T1:T2, else
// over its final averaging window (output.average_window before its last sample, start
// excluded: the window of its end-of-run summary). Its H is that of the averaged phi; its
// segregation index is given as the last sample's in the window and the window's mean.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "experiments/observables_steady.hpp"
#include "experiments/profile_diff.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct TimeWindow {
  double from = 0.0;
  double to = 0.0;
};

// "T1:T2" with T1 < T2; std::invalid_argument naming the text otherwise.
TimeWindow parse_time_window(const std::string& text);
// "phi_c,phi,vx"; std::invalid_argument naming an unknown field.
std::vector<std::string> parse_field_list(const std::string& text);

struct RunAverage {
  std::string run_id;
  experiments::Profile average;
  double flow_height = experiments::kNaN;
  double segregation_last = experiments::kNaN;  // raw index of the window's last sample
  double segregation_mean = experiments::kNaN;  // mean raw index over the window
  // its standard error from 5 batches of the averaged samples (experiments/batch_error.hpp);
  // NaN with fewer than 5 samples
  double segregation_error = experiments::kNaN;
  std::size_t samples = 0;
  double first_time = 0.0, last_time = 0.0;  // of the averaged samples
  // The steady-state test over the same samples (experiments/observables_steady.hpp): an
  // average of a flow that is not steady says so wherever it is shown.
  experiments::SteadyState steady;
};

// The average of run `run_id` (see above). Throws if the run has no profile samples in
// the window.
RunAverage run_average(const storage::RunStore& store, const std::string& run_id,
                       const std::optional<TimeWindow>& window);

struct DiffReport {
  RunAverage a, b;
  std::vector<experiments::FieldDifference> fields;
};

DiffReport diff_runs(const storage::RunStore& store, const std::string& run_a,
                     const std::string& run_b, const std::vector<std::string>& fields,
                     const std::optional<TimeWindow>& window);

// The report as JSON (NaN as null), the input of cli/chute_diff_plot.py.
void write_diff_json(const DiffReport& report, const std::filesystem::path& file);

}  // namespace chute::provenance
