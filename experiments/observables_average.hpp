// Time averages of profiles over a window of samples (the paper: every 200 tau, averaged
// over the final 2000 tau).
#pragma once

#include <cstdint>
#include <vector>

#include "experiments/observables.hpp"

namespace chute::experiments {

// The samples that belong to "the final `width` of the run whose last sample is at
// end_time": those with end_time - width < t <= end_time. The start is exclusive so a
// window of 2000 tau sampled every 200 tau holds 10 samples, each standing for its own
// 200 tau. Decided on the samples' nominal times (provenance/run/run_schedule.hpp), with half a
// step of tolerance so rounding can neither add nor drop the sample at the window's start:
// deciding it on rounded step counts let a 50 tau window sampled every 5 tau hold 11.
// width == 0 means no limit (every sample up to end_time).
struct AveragingWindow {
  double end_time = 0.0;
  double width = 0.0;
  double tolerance = 0.0;  // dt / 2

  static AveragingWindow from_time(double end_time, double width, double dt);
  // The window does not reach back before `first_time` (the first sample): all are in it.
  bool unlimited(double first_time) const;
  bool contains(double time) const;
  // The first step whose sample can lie in the window of a run whose last sample is at
  // end_step, for reading only the profiles needed (storage::ReadOptions).
  std::uint64_t first_step(std::uint64_t end_step, double dt) const;
};

// Averages profiles as ratios of sums over the samples, i.e. the area-weighted definitions
// of profiles.hpp extended over time as well as over x and y:
//   phi, phi_fine, phi_coarse, weights: plain means over samples;
//   phi_c = sum phi_coarse / sum phi;  v = sum (phi v) / sum phi;
//   var_s = sum (weight_s var_s) / sum weight_s  (each sample's variance about its own
//           bin mean, pooled; bin-mean drift between samples is not counted as variance);
//   shear_rate = central differences of the averaged v_x.
// A bin that is empty in some samples is averaged over the samples where it is not, with
// their weights, so nothing is NaN unless the bin was empty throughout.
class ProfileAccumulator {
 public:
  void add(const Profile& p);
  std::size_t count() const { return count_; }
  // Throws std::logic_error if no sample was added.
  Profile mean() const;

 private:
  std::size_t count_ = 0;
  Profile sum_;  // sums as described above, on the first sample's grids
  std::vector<double> sum_phi_v_[3];
};

}  // namespace chute::experiments
