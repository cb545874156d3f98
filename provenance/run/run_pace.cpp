#include "provenance/run/run_pace.hpp"

#include <algorithm>
#include <limits>
#include <variant>

namespace chute::provenance {

double recent_steps_per_second(const std::vector<storage::Event>& events, std::size_t segments) {
  std::vector<double> paces;
  for (std::size_t k = events.size(); k-- > 1 && paces.size() < segments;) {
    const auto* a = std::get_if<storage::Advanced>(&events[k].body);
    if (!a || a->to_step <= a->from_step) continue;
    const double seconds =
        static_cast<double>(events[k].wall_time_ns - events[k - 1].wall_time_ns) * 1e-9;
    if (seconds > 0.0) paces.push_back(static_cast<double>(a->to_step - a->from_step) / seconds);
  }
  if (paces.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(paces.begin(), paces.end());
  const std::size_t n = paces.size();
  return n % 2 ? paces[n / 2] : 0.5 * (paces[n / 2 - 1] + paces[n / 2]);
}

}  // namespace chute::provenance
