#include "experiments/burst_catalogue.hpp"

#include <algorithm>
#include <cmath>

namespace chute::experiments {

namespace {

double mean_over(const std::vector<double>& t, const std::vector<double>& v, double t1, double t2) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t1 && t[i] <= t2 && std::isfinite(v[i])) {
      sum += v[i];
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) : kNaN;
}

std::size_t nearest(const std::vector<double>& t, double at) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (std::abs(t[i] - at) < std::abs(t[best] - at)) best = i;
  return best;
}

// The height where the local order fell first in [start, peak], or NaN.
double onset_height(const std::vector<TimedProfile>& profiles,
                    const std::vector<LayerOrder>& orders, const Burst& b,
                    const CatalogueOptions& o) {
  // The local order before: the mean of Lambda(z) over the reference window.
  std::vector<double> before;
  std::vector<std::size_t> count;
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const double t = profiles[i].time;
    if (t < b.start_time - o.reference || t >= b.start_time || orders[i].local.empty()) continue;
    if (before.empty()) {
      before.assign(orders[i].local.size(), 0.0);
      count.assign(orders[i].local.size(), 0);
    }
    for (std::size_t k = 0; k < before.size() && k < orders[i].local.size(); ++k)
      if (std::isfinite(orders[i].local[k])) {
        before[k] += orders[i].local[k];
        ++count[k];
      }
  }
  if (before.empty()) return kNaN;
  for (std::size_t k = 0; k < before.size(); ++k)
    before[k] = count[k] > 0 ? before[k] / static_cast<double>(count[k]) : kNaN;
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const double t = profiles[i].time;
    if (t < b.start_time || t > b.peak_time || orders[i].local.empty()) continue;
    double worst = 0.0;
    std::size_t at = 0;
    for (std::size_t k = 0; k < before.size() && k < orders[i].local.size(); ++k) {
      const double now = orders[i].local[k];
      if (!std::isfinite(now) || !(before[k] > 0.0)) continue;
      const double drop = 1.0 - now / before[k];
      if (drop > worst) {
        worst = drop;
        at = k;
      }
    }
    if (worst > o.order_drop) return profiles[i].profile.grid.centre(at);
  }
  return kNaN;
}

}  // namespace

BurstStatistics burst_statistics(const std::vector<double>& starts) {
  BurstStatistics s;
  s.count = starts.size();
  for (std::size_t k = 1; k < starts.size(); ++k) s.waiting_times.push_back(starts[k] - starts[k - 1]);
  const std::size_t n = s.waiting_times.size();
  if (n == 0) return s;
  double sum = 0.0;
  for (double w : s.waiting_times) sum += w;
  s.mean_wait = sum / static_cast<double>(n);
  if (n < 2) return s;
  double ss = 0.0;
  for (double w : s.waiting_times) ss += (w - s.mean_wait) * (w - s.mean_wait);
  s.cv = std::sqrt(ss / static_cast<double>(n - 1)) / s.mean_wait;
  return s;
}

BurstCatalogue catalogue_bursts(const std::vector<KineticEnergySample>& energy,
                                const std::vector<TimedProfile>& profiles,
                                const std::vector<std::pair<std::uint64_t, double>>& checkpoints,
                                const CatalogueOptions& o) {
  BurstCatalogue c;
  std::vector<double> ht, h;
  std::vector<LayerOrder> orders;
  for (const auto& p : profiles) {
    ht.push_back(p.time);
    h.push_back(p.segregation.flow_height);
    orders.push_back(layer_order(p.profile.grid, p.profile.phi_c, p.segregation.flow_height, o.order));
    c.order_time.push_back(p.time);
    c.order.push_back(orders.back().order);
  }
  std::vector<double> starts;
  for (const Burst& b : detect_bursts(energy, ht, h, o.energy)) {
    CataloguedBurst e;
    e.burst = b;
    e.swelling = b.flow_height_max - b.flow_height_start;
    if (!(e.swelling >= o.swell)) continue;  // the energy rose, the pile did not swell
    e.peak_over_baseline = b.baseline_energy > 0.0 ? b.peak_energy / b.baseline_energy : kNaN;
    e.recovery_time = b.end_time - b.peak_time;
    if (!profiles.empty()) {
      e.order_before = mean_over(c.order_time, c.order, b.start_time - o.reference, b.start_time);
      e.order_peak = c.order[nearest(c.order_time, b.peak_time)];
      e.order_after = mean_over(c.order_time, c.order, b.end_time, b.end_time + o.reference);
      e.onset_height = onset_height(profiles, orders, b, o);
    }
    for (const auto& [step, time] : checkpoints)
      if (step <= b.start_step && (!e.checkpoint_step || step > *e.checkpoint_step)) {
        e.checkpoint_step = step;
        e.checkpoint_time = time;
      }
    starts.push_back(b.start_time);
    c.bursts.push_back(e);
  }
  c.statistics = burst_statistics(starts);
  return c;
}

}  // namespace chute::experiments
