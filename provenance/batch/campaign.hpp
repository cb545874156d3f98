// A campaign: a study's grid of (alpha, f_c) runs defined in one file in the repository
// (experiments/campaigns/NAME.toml), run and resumed with `chute campaign run`, and published
// as small files anyone can reproduce by hash (`chute campaign report`).
//
// The file holds a manifest table (`[manifest]`, with any preset), the grid, and per-alpha
// tables merged over the manifest (`[per_alpha."8".geometry]`), since a study's box and depth
// must grow with the coarse diameter. Optional `[variants.NAME]` tables (say
// `[variants.mixed.initial] layout = "mixed"`) multiply the grid: each (alpha, f_c) point is
// run once per variant, its patch merged last, its label "a8-fc0.3-NAME". A point's manifest
// is that merge with particles.alpha and particles.coarse_mass_fraction set, validated like
// any manifest before anything runs.
//
// Its results folder (the file's `results` key, relative to the file) receives, per point,
// `points/<label>/manifest.toml` (the canonical text whose SHA-256 is the run id) and
// `points/<label>/events.log` (the event log, every recorded digest) and its profiles.h5 once
// the point has finished: `chute reproduce FOLDER` verifies its bits on any machine, and
// `campaign report` draws it without a store; and
// while it has not, `carry/<label>.bundle`
// with its latest checkpoint: the repository alone carries an unfinished campaign to another
// machine, where `chute campaign run` imports the carried bundles and resumes them.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "provenance/batch/sweep.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct CampaignPoint {
  std::string label;    // "a8-fc0.3", "a8-fc0.3-mixed": folder and bundle names
  std::string variant;  // the [variants.NAME] it comes from; empty without variants
  SweepPoint point;
  // The budget before anything runs: mobile particles of the built pile, and the steps of
  // settling (at most) and flow. Their product, particle-steps, divided by a measured
  // rate gives the core-hours (`chute campaign status`).
  std::uint64_t mobile_particles = 0;
  std::uint64_t coarse_particles = 0;  // of the mobile ones
  std::uint64_t steps = 0;
  // The steps its recorded run has yet to take, set by bind_recorded_runs: to the end of its
  // flow once the flow has started (settling may have ended before its most), else to the
  // planned total. Unset without a recorded run: all of `steps` are left.
  std::optional<std::uint64_t> steps_left;
  double particle_steps() const {
    return static_cast<double>(mobile_particles) * static_cast<double>(steps);
  }
  double particle_steps_left() const {
    return static_cast<double>(mobile_particles) * static_cast<double>(steps_left.value_or(steps));
  }
};

struct Campaign {
  std::string name;
  std::filesystem::path file;
  std::filesystem::path results;  // resolved against the file's folder
  std::vector<CampaignPoint> points;
};

// NAME is a file, or experiments/campaigns/NAME.toml under the current folder or the
// source tree this binary was built from. ManifestError naming the file and the key for a
// bad file, or the folders searched for an unknown name.
std::filesystem::path find_campaign(const std::string& name);

// Reads and plans the campaign; every point validated. ManifestError on a problem.
Campaign load_campaign(const std::filesystem::path& file);

// The points to run, least work left first (particle_steps_left, after bind_recorded_runs) so
// an interrupted campaign has finished as many as its time allowed, and a started point goes
// on before a new one of the same cost starts (a variant added to a running campaign waits
// for a free job instead of pausing a started point); a point whose finished run is
// published (on another machine, say) is left out: its record is its result.
std::vector<SweepPoint> execution_order(const Campaign& c);

std::filesystem::path carry_bundle(const Campaign& c, const CampaignPoint& p);
std::filesystem::path published_folder(const Campaign& c, const CampaignPoint& p);

// A point's run id is that of its manifest and this build; a point already recorded by
// another build (published, carried, or in the store) continues as that run, whose record
// names the build that made it. This sets every point's run id to its recorded run, if any:
// its published record, else the run of `store` with its parameters that got furthest.
void bind_recorded_runs(const storage::RunStore& store, Campaign& c);

// Imports the carried bundle of every point that has one and no run in `store` or published
// record yet, then binds the points to their recorded runs. Returns the labels imported.
std::vector<std::string> import_carried(storage::RunStore& store, Campaign& c);

// Brings the results folder up to date with the store: a finished point gets its published
// manifest and log and loses its carried bundle; an unfinished point with a checkpoint
// gets a carried bundle of its latest checkpoint (replaced). Returns one line per change.
std::vector<std::string> publish_points(const storage::RunStore& store, const Campaign& c);

// One row of summary.csv. A point not in the store is read from its published record.
struct CampaignRow {
  std::string label;
  std::string variant;
  double alpha = 0.0;
  double coarse_mass_fraction = 0.0;
  std::string run_id;
  std::string state;       // finished, stopped, failed, unfinished, carried, not started
  double flow_time = 0.0;  // reached
  double duration = 0.0;   // the manifest's
  // The segregation index normalized to +1 at the start of flow, as the paper's Fig. 3: of
  // the last sample, and its mean over the averaging window's samples; and the raw index
  // 2 (COM_c - COM_f) / H of the last sample and over the window.
  double index_final = experiments::kNaN;
  double index_window_mean = experiments::kNaN;
  double index_final_raw = experiments::kNaN;
  double index_window_mean_raw = experiments::kNaN;
  // The window means' standard errors (5 batches: experiments/batch_error.hpp).
  double index_window_error = experiments::kNaN;
  double index_window_error_raw = experiments::kNaN;
  // Normalizing needs the paper's stacked start (index near +1 at t = 0): a mixed start's
  // index starts near 0 (dividing by it is noise) and an inverted one's near -1 (dividing
  // flips the sign). Other starts are judged by the raw index; see judged_index*.
  bool normalizable = true;
  double judged_index_final() const { return normalizable ? index_final : index_final_raw; }
  double judged_index_window_mean() const {
    return normalizable ? index_window_mean : index_window_mean_raw;
  }
  double judged_index_window_error() const {
    return normalizable ? index_window_error : index_window_error_raw;
  }
  std::string steady;  // yes, no, - (not finished)
  // An unfinished run in the store: its recent pace (provenance/run/run_pace.hpp) and the
  // hours its steps left take at that pace. NaN otherwise.
  double steps_per_second = experiments::kNaN;
  double hours_left = experiments::kNaN;
  std::size_t bursts = 0;
  double flow_height = experiments::kNaN;  // H of the window average
  std::filesystem::path profiles;          // the file the row was read from, if any
};

// A point's published record, if it holds the finished run of that point.
std::optional<storage::RunStatus> published_status(const Campaign& c, const CampaignPoint& p);

// The rows from the store (and, for points only carried, from their bundles' logs).
std::vector<CampaignRow> campaign_rows(const storage::RunStore& store, const Campaign& c);

// summary.csv text of `rows`.
std::string summary_csv(const std::vector<CampaignRow>& rows);

// The paper's f_c* per alpha: the coarse mass fraction at which the coarse are spread
// uniformly over the depth, below which they sink (reverse segregation) and above which
// they rise. Estimated as the zero of the segregation index against f_c (its window mean
// where a point finished, else its last value) over the points from the paper's stacked
// start (the others bracket a point's steady index; they are not a second curve), linear
// between the two grid points that bracket the first sign change from below zero to
// above; `below_grid` when every point with an index is usual (f_c* under the lowest of
// them), `above_grid` when every one is reverse (f_c* over the highest).
struct FcStar {
  double alpha = 0.0;
  double value = experiments::kNaN;
  bool below_grid = false;
  bool above_grid = false;
  std::size_t points = 0;                                          // points with an index
  double lowest = experiments::kNaN, highest = experiments::kNaN;  // their f_c range
};
std::vector<FcStar> fc_star(const std::vector<CampaignRow>& rows);

}  // namespace chute::provenance
