// Burst detection in the kinetic-energy series (the paper's intermittent flow instability
// at alpha = 6, 8 and f_c ~ 0.6-0.8: "periodic bursts of activity that rapidly swelled the
// pile and were associated with temporarily increased kinetic energy").
//
// Baseline: the running median of the total kinetic energy over a centred time window
// (robust: a burst shorter than half the window cannot drag its own baseline up).
// A burst is a maximal run of samples with E > factor * baseline, widened on both sides
// while E > release_factor * baseline (so start and end are where the excursion really
// begins and ends, not where it crosses the high threshold), with overlapping runs merged.
// It must be bracketed by samples at or below the release level on both sides: an
// excursion still open at the end of the series (or already open at its start, or at
// skip_until) is not reported, since a flow that is still accelerating looks the same.
#pragma once

#include <cstddef>
#include <vector>

#include "experiments/observables.hpp"

namespace chute::experiments {

struct BurstOptions {
  double factor = 3.0;             // detection threshold, multiples of the baseline
  double release_factor = 1.5;     // extent threshold, 1 <= release_factor <= factor
  double baseline_window = 500.0;  // width of the running-median window, time units
  double skip_until = 0.0;         // ignore samples before this time (start-up transient)
};

// Median of the values whose times lie within +- window/2 of each sample's time. Times
// must be nondecreasing. O(n log w).
std::vector<double> running_median(const std::vector<double>& time,
                                   const std::vector<double>& value, double window);

// Linear interpolation of (time, value) at t, clamped to the end values; NaN if empty.
double interpolate(const std::vector<double>& time, const std::vector<double>& value, double t);

// Bursts of `energy` (ordered by time). The flow height series (times and H, e.g. from
// the profile samples) gives each burst's H at start and end by interpolation, and its
// maximum over the burst; pass empty vectors if there is none (the H fields stay NaN).
std::vector<Burst> detect_bursts(const std::vector<KineticEnergySample>& energy,
                                 const std::vector<double>& height_time,
                                 const std::vector<double>& height, const BurstOptions& options);

}  // namespace chute::experiments
