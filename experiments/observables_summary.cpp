#include "experiments/observables_summary.hpp"

#include <stdexcept>

#include "experiments/observables_average.hpp"
#include "experiments/observables_segregation.hpp"
#include "experiments/profiles.hpp"

namespace chute::experiments {

std::uint64_t summary_first_step(std::uint64_t end_step, const SummaryOptions& o) {
  return AveragingWindow::from_time(0.0, o.average_window, o.dt).first_step(end_step, o.dt);
}

RunSummary summarize(const std::vector<TimedProfile>& samples,
                     const std::vector<KineticEnergySample>& energy, const SummaryOptions& o,
                     std::optional<Rdf> rdf) {
  if (samples.empty()) throw std::invalid_argument("summarize: no profile samples");
  const AveragingWindow window =
      AveragingWindow::from_time(samples.back().time, o.average_window, o.dt);

  RunSummary s;
  ProfileAccumulator acc;
  for (const auto& sample : samples) {
    if (window.contains(sample.time)) acc.add(sample.profile);
  }
  s.window_end_time = samples.back().time;
  // With no effective limit every sample is averaged; report the span they cover.
  s.window_start_time = window.unlimited(samples.front().time)
                            ? samples.front().time
                            : s.window_end_time - o.average_window;
  s.samples = acc.count();
  s.average = acc.mean();
  s.rolling_width = 2.0 * (1.0 + o.alpha);
  s.phi_c_window = rolling_mean(s.average.phi_c, s.average.grid, s.rolling_width);
  s.flow_height = flow_height(s.average);
  if (s.flow_height > 0.0) {
    try {
      s.bagnold = fit_bagnold(s.average, s.flow_height, o.bagnold);
    } catch (const std::invalid_argument&) {
      // Too few bins under H to fit: leave the fit NaN rather than fail the summary.
    }
  }

  std::vector<double> ht, h;
  for (const auto& sample : samples) {
    ht.push_back(sample.time);
    h.push_back(sample.segregation.flow_height);
  }
  s.bursts = detect_bursts(energy, ht, h, o.bursts);
  s.steady =
      steady_state(samples, energy, window, s.window_end_time - s.window_start_time, o.steady);
  s.rdf = std::move(rdf);
  return s;
}

}  // namespace chute::experiments
