// The burst catalogue (issue 27): the paper's signature of a burst, "periodic bursts of
// activity that rapidly swelled the pile and were associated with temporarily increased
// kinetic energy ... the disruption of alternating, ordered fine and coarse particle
// layers", as a table a physicist can ask questions of.
//
// Detection, with thresholds the caller sets (`chute bursts --ke-factor ... --swell ...`):
//   1. the kinetic energy rises above `energy.factor` x its running median and falls back
//      below `energy.release_factor` x it (bursts.hpp: an excursion still open at the end,
//      a flow that is still accelerating, is not a burst);
//   2. and the pile swells: H rises by at least `swell` d above its value at the start.
// For each burst: start, peak and end (time and step), peak over baseline kinetic energy,
// the swelling (H max - H at start), the layers' order Lambda (layer_order.hpp) before
// (mean over `reference` time units before the start), at the peak and after (mean over
// `reference` after the end), the recovery time (peak to end), the height where the order
// fell first (the first profile sample after the start at which the local order Lambda(z)
// somewhere fell below (1 - order_drop) of its value before: the bin where it fell most),
// and the latest checkpoint at or before the start, where a replay or fork begins.
//
// Statistics: the waiting times between successive starts, their mean and coefficient of
// variation CV = sample standard deviation / mean (periodic bursts give CV ~ 0, a Poisson
// process CV ~ 1; needs three bursts, two waits).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "experiments/bursts.hpp"
#include "experiments/layer_order.hpp"
#include "experiments/observables.hpp"

namespace chute::experiments {

struct CatalogueOptions {
  BurstOptions energy;
  double swell = 0.5;       // d: the least rise of H above its start value
  double reference = 20.0;  // time units before the start (and after the end) for the order
  double order_drop = 0.3;  // the local order "fell" below (1 - order_drop) x before
  LayerOrderOptions order;  // alpha and the bulk
};

struct CataloguedBurst {
  Burst burst;  // times, steps, peak and baseline energy, H at start, end and max
  double peak_over_baseline = kNaN;
  double swelling = kNaN;  // H max - H at start, d
  double order_before = kNaN, order_peak = kNaN, order_after = kNaN;
  double recovery_time = kNaN;  // peak to end
  double onset_height = kNaN;   // d; NaN if the local order fell nowhere
  std::optional<std::uint64_t> checkpoint_step;  // latest at or before the start
  double checkpoint_time = kNaN;
};

struct BurstStatistics {
  std::size_t count = 0;
  std::vector<double> waiting_times;  // between successive starts
  double mean_wait = kNaN;
  double cv = kNaN;  // sample standard deviation / mean; NaN for fewer than two waits
};

struct BurstCatalogue {
  std::vector<CataloguedBurst> bursts;
  BurstStatistics statistics;
  std::vector<double> order_time, order;  // Lambda of every profile sample
};

// `profiles` in time order (their phi_c, H and times); `checkpoints` the steps of the
// run's stored checkpoints with their flow times.
BurstCatalogue catalogue_bursts(const std::vector<KineticEnergySample>& energy,
                                const std::vector<TimedProfile>& profiles,
                                const std::vector<std::pair<std::uint64_t, double>>& checkpoints,
                                const CatalogueOptions& options);

// The waiting-time statistics of bursts starting at `starts` (in order).
BurstStatistics burst_statistics(const std::vector<double>& starts);

}  // namespace chute::experiments
