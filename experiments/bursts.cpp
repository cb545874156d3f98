#include "experiments/bursts.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace chute::experiments {

namespace {

// Median of a multiset of values under insertions and removals: `low` holds the smaller
// half (its largest element last), `high` the larger; sizes differ by at most one.
class SlidingMedian {
 public:
  void insert(double v) {
    if (low_.empty() || v <= *low_.rbegin()) {
      low_.insert(v);
    } else {
      high_.insert(v);
    }
    balance();
  }
  void erase(double v) {
    auto it = low_.find(v);
    if (it != low_.end()) {
      low_.erase(it);
    } else {
      high_.erase(high_.find(v));
    }
    balance();
  }
  double median() const {
    if (low_.size() > high_.size()) return *low_.rbegin();
    return 0.5 * (*low_.rbegin() + *high_.begin());
  }

 private:
  void balance() {
    while (low_.size() > high_.size() + 1) {
      high_.insert(*low_.rbegin());
      low_.erase(std::prev(low_.end()));
    }
    while (high_.size() > low_.size()) {
      low_.insert(*high_.begin());
      high_.erase(high_.begin());
    }
  }
  std::multiset<double> low_, high_;
};

}  // namespace

std::vector<double> running_median(const std::vector<double>& t, const std::vector<double>& v,
                                   double window) {
  if (t.size() != v.size()) throw std::invalid_argument("running_median: sizes differ");
  const std::size_t n = v.size();
  std::vector<double> out(n, kNaN);
  SlidingMedian m;
  std::size_t lo = 0, hi = 0;  // the window is [lo, hi)
  const double half = 0.5 * window;
  for (std::size_t i = 0; i < n; ++i) {
    while (hi < n && t[hi] <= t[i] + half) m.insert(v[hi++]);
    while (t[lo] < t[i] - half) m.erase(v[lo++]);
    out[i] = m.median();
  }
  return out;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty()) return kNaN;
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  const std::size_t i = j - 1;
  if (t[j] == t[i]) return v[i];
  const double w = (x - t[i]) / (t[j] - t[i]);
  return v[i] + w * (v[j] - v[i]);
}

std::vector<Burst> detect_bursts(const std::vector<KineticEnergySample>& energy,
                                 const std::vector<double>& height_time,
                                 const std::vector<double>& height, const BurstOptions& o) {
  if (!(o.factor >= 1.0) || !(o.release_factor >= 1.0) || o.release_factor > o.factor) {
    throw std::invalid_argument("detect_bursts: need 1 <= release_factor <= factor");
  }
  const std::size_t n = energy.size();
  std::vector<double> t(n), e(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = energy[i].time;
    e[i] = energy[i].total();
  }
  const std::vector<double> base = running_median(t, e, o.baseline_window);
  auto eligible = [&](std::size_t i) { return t[i] >= o.skip_until; };
  auto above = [&](std::size_t i, double f) { return eligible(i) && e[i] > f * base[i]; };

  // Runs above the detection threshold, widened to the release threshold, then merged.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < n;) {
    if (!above(i, o.factor)) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end + 1 < n && above(end + 1, o.factor)) ++end;
    std::size_t lo = i, hi = end;
    while (lo > 0 && above(lo - 1, o.release_factor)) --lo;
    while (hi + 1 < n && above(hi + 1, o.release_factor)) ++hi;
    // An excursion must rise from and return to the baseline inside the series: one that
    // runs off either end (a flow still accelerating when the run stops, a pile not yet
    // settled at the start) cannot be told apart from a change of the baseline itself.
    const bool bracketed = lo > 0 && hi + 1 < n && eligible(lo - 1);
    if (!bracketed) {
      i = std::max(end, hi) + 1;
      continue;
    }
    if (!runs.empty() && lo <= runs.back().second + 1) {
      runs.back().second = std::max(runs.back().second, hi);
    } else {
      runs.emplace_back(lo, hi);
    }
    i = std::max(end, hi) + 1;
  }

  std::vector<Burst> bursts;
  for (const auto& [lo, hi] : runs) {
    Burst b;
    std::size_t peak = lo;
    for (std::size_t i = lo; i <= hi; ++i) {
      if (e[i] > e[peak]) peak = i;
    }
    b.start_step = energy[lo].step;
    b.peak_step = energy[peak].step;
    b.end_step = energy[hi].step;
    b.start_time = t[lo];
    b.peak_time = t[peak];
    b.end_time = t[hi];
    b.peak_energy = e[peak];
    b.baseline_energy = base[peak];
    if (!height.empty()) {
      b.flow_height_start = interpolate(height_time, height, b.start_time);
      b.flow_height_end = interpolate(height_time, height, b.end_time);
      b.flow_height_max = std::max(b.flow_height_start, b.flow_height_end);
      for (std::size_t k = 0; k < height.size(); ++k) {
        if (height_time[k] >= b.start_time && height_time[k] <= b.end_time) {
          b.flow_height_max = std::max(b.flow_height_max, height[k]);
        }
      }
    }
    bursts.push_back(b);
  }
  return bursts;
}

}  // namespace chute::experiments
