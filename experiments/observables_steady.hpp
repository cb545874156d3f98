// Steady state as an observable: is the flow over the averaging window steady?
//
// A least-squares line through the kinetic energy and through H over the window; the flow
// is steady when the line's relative change across the window, slope * W / mean, is within
// a tolerance for both. A linear fit, not the first and last values, so fluctuations of a
// few-thousand-particle flow average out over the window's hundreds of samples.
#pragma once

#include <vector>

#include "experiments/observables.hpp"
#include "experiments/observables_average.hpp"

namespace chute::experiments {

struct SteadyOptions {
  // 5 % across the window: well above the fit's scatter in a steady flow, well below the
  // +10 % per 50 tau of the old demo's accelerating 25-degree pile.
  double kinetic_energy_tolerance = 0.05;
  // 1 % across the window: a flow that dilates, compacts or erodes changes H by more.
  double flow_height_tolerance = 0.01;
};

// The line through (t[k], y[k]); `span` is the width the relative change is taken across.
// Non-finite values are skipped; fewer than 3 points give NaN slope and change.
LinearTrend linear_trend(const std::vector<double>& t, const std::vector<double>& y, double span);

// The test over the samples inside `window` (the summary's averaging window).
SteadyState steady_state(const std::vector<TimedProfile>& samples,
                         const std::vector<KineticEnergySample>& energy,
                         const AveragingWindow& window, double span, const SteadyOptions& options);

}  // namespace chute::experiments
