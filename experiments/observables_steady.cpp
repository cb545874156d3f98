#include "experiments/observables_steady.hpp"

#include <cmath>

namespace chute::experiments {

LinearTrend linear_trend(const std::vector<double>& t, const std::vector<double>& y, double span) {
  LinearTrend out;
  double n = 0.0, st = 0.0, sy = 0.0;
  for (std::size_t k = 0; k < t.size() && k < y.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) continue;
    n += 1.0;
    st += t[k];
    sy += y[k];
  }
  out.samples = static_cast<std::size_t>(n);
  if (out.samples == 0) return out;
  const double tm = st / n, ym = sy / n;
  out.mean = ym;
  if (out.samples < 3) return out;
  // Centred sums: the times of a long run are large next to the window.
  double stt = 0.0, sty = 0.0;
  for (std::size_t k = 0; k < t.size() && k < y.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) continue;
    stt += (t[k] - tm) * (t[k] - tm);
    sty += (t[k] - tm) * (y[k] - ym);
  }
  if (!(stt > 0.0)) return out;
  out.slope = sty / stt;
  out.change = out.slope * span / ym;
  return out;
}

SteadyState steady_state(const std::vector<TimedProfile>& samples,
                         const std::vector<KineticEnergySample>& energy,
                         const AveragingWindow& window, double span, const SteadyOptions& o) {
  SteadyState s;
  s.span = span;
  s.kinetic_energy_tolerance = o.kinetic_energy_tolerance;
  s.flow_height_tolerance = o.flow_height_tolerance;
  std::vector<double> t, y;
  for (const auto& e : energy) {
    if (!window.contains(e.time)) continue;
    t.push_back(e.time);
    y.push_back(e.total());
  }
  s.kinetic_energy = linear_trend(t, y, span);
  t.clear();
  y.clear();
  for (const auto& p : samples) {
    if (!window.contains(p.time)) continue;
    t.push_back(p.time);
    y.push_back(p.segregation.flow_height);
  }
  s.flow_height = linear_trend(t, y, span);
  // NaN (too few samples) fails both comparisons: not shown to be steady.
  s.steady = std::abs(s.kinetic_energy.change) <= o.kinetic_energy_tolerance &&
             std::abs(s.flow_height.change) <= o.flow_height_tolerance;
  return s;
}

}  // namespace chute::experiments
