#include "experiments/layer_order.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace chute::experiments {

namespace {

// The bulk's defined bins: centres and phi_c minus its rolling mean over one layer
// wavelength lambda0 (over every defined bin, so the bulk's edges see their neighbours).
// The rolling mean keeps a gradient and removes a layering of that wavelength exactly, so
// the difference is the layering (a sharp step leaves a pulse one wavelength wide, which
// reads as a weak order). A wavelength lambda is kept with the gain 1 - sinc(pi lambda0 /
// lambda), which the amplitude is divided by.
struct Bulk {
  std::vector<std::size_t> bin;
  std::vector<double> z, d;
};

// The bins within a window: |j - k| * width < lambda / 2, i.e. up to this many on each side.
std::size_t half_window(double width, double lambda) {
  const double m = 0.5 * lambda / width;
  return m > 1.0 ? static_cast<std::size_t>(std::ceil(m)) - 1 : 0;
}

// Moving means over +-half bins by prefix sums (linear in the bins: a paper-scale profile
// has 10^4 of them), of the entries `use` marks.
template <class T>
std::vector<T> moving_mean(const std::vector<T>& value, const std::vector<char>& use,
                           std::size_t half) {
  const std::size_t n = value.size();
  std::vector<T> sum(n + 1, T{});
  std::vector<std::size_t> count(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    sum[k + 1] = sum[k] + (use[k] ? value[k] : T{});
    count[k + 1] = count[k] + (use[k] ? 1 : 0);
  }
  std::vector<T> mean(n, T{});
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t lo = k > half ? k - half : 0, hi = std::min(n - 1, k + half);
    const std::size_t m = count[hi + 1] - count[lo];
    if (m > 0) mean[k] = (sum[hi + 1] - sum[lo]) / static_cast<double>(m);
  }
  return mean;
}

Bulk detrended_bulk(const ZGrid& grid, const std::vector<double>& phi_c, double h, double lambda0,
                    const LayerOrderOptions& o) {
  Bulk b;
  const std::size_t n = std::min(grid.count, phi_c.size());
  std::vector<double> value(phi_c.begin(), phi_c.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<char> defined(n);
  for (std::size_t k = 0; k < n; ++k) defined[k] = std::isfinite(value[k]);
  const auto trend = moving_mean(value, defined, half_window(grid.width, lambda0));
  for (std::size_t k = 0; k < n; ++k) {
    const double z = grid.centre(k);
    if (!(z > o.bulk_low * h && z < o.bulk_high * h && defined[k])) continue;
    b.bin.push_back(k);
    b.z.push_back(z);
    b.d.push_back(value[k] - trend[k]);
  }
  return b;
}

}  // namespace

LayerOrder layer_order(const ZGrid& grid, const std::vector<double>& phi_c, double h,
                       const LayerOrderOptions& o) {
  LayerOrder out;
  if (!(h > 0.0)) return out;
  const double lambda0 = 1.0 + o.alpha;
  const Bulk b = detrended_bulk(grid, phi_c, h, lambda0, o);
  if (b.z.size() < 8) return out;
  const std::size_t n = b.z.size();
  // Hann window over the bulk's bins, in bin order.
  std::vector<double> w(n);
  double wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                static_cast<double>(n - 1));
    wsum += w[i];
  }
  double best_raw = kNaN;
  for (std::size_t j = 0; j < o.lambdas; ++j) {
    const double f = o.lambdas > 1 ? static_cast<double>(j) / static_cast<double>(o.lambdas - 1)
                                   : 0.0;
    const double lambda = lambda0 * (o.lambda_low + f * (o.lambda_high - o.lambda_low));
    std::complex<double> sum = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      sum += w[i] * b.d[i] * std::polar(1.0, 2.0 * std::numbers::pi * b.z[i] / lambda);
    // The wavelength is the one whose raw amplitude is largest (the gain correction would
    // favour the longest wavelengths, where it is largest); its amplitude then corrected.
    const double raw = 2.0 * std::abs(sum) / wsum;
    if (!(raw <= best_raw)) {  // the first, or a larger amplitude
      best_raw = raw;
      out.wavelength = lambda;
    }
  }
  const double x = std::numbers::pi * lambda0 / out.wavelength;
  out.order = best_raw / (1.0 - std::sin(x) / x);
  // Local order: demodulation at the global wavelength, a moving mean over one wavelength
  // of the bulk's bins.
  out.local.assign(grid.count, kNaN);
  std::vector<std::complex<double>> c(grid.count);
  std::vector<char> in_bulk(grid.count, 0);
  for (std::size_t i = 0; i < n; ++i) {
    c[b.bin[i]] = b.d[i] * std::polar(1.0, 2.0 * std::numbers::pi * b.z[i] / out.wavelength);
    in_bulk[b.bin[i]] = 1;
  }
  const auto local = moving_mean(c, in_bulk, half_window(grid.width, out.wavelength));
  for (std::size_t i = 0; i < n; ++i) out.local[b.bin[i]] = 2.0 * std::abs(local[b.bin[i]]);
  return out;
}

}  // namespace chute::experiments
