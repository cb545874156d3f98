#include "experiments/batch_error.hpp"

#include <cmath>
#include <limits>

namespace chute::experiments {

double batch_standard_error(const std::vector<double>& t, const std::vector<double>& y,
                            double start, double end, std::size_t batches) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  if (batches < 2 || t.size() != y.size()) return none;
  std::vector<double> in;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > start && t[k] <= end && std::isfinite(y[k])) in.push_back(y[k]);
  const std::size_t n = in.size();
  if (n < batches) return none;
  std::vector<double> means;
  std::size_t from = 0;
  for (std::size_t b = 0; b < batches; ++b) {
    const std::size_t size = n / batches + (b < n % batches ? 1 : 0);
    double sum = 0.0;
    for (std::size_t k = from; k < from + size; ++k) sum += in[k];
    means.push_back(sum / static_cast<double>(size));
    from += size;
  }
  double mean = 0.0;
  for (double m : means) mean += m;
  mean /= static_cast<double>(batches);
  double squares = 0.0;
  for (double m : means) squares += (m - mean) * (m - mean);
  const double count = static_cast<double>(batches);
  return std::sqrt(squares / (count - 1.0)) / std::sqrt(count);
}

}  // namespace chute::experiments
