// The layers' order (experiments/layer_order.hpp) on constructed phi_c(z) profiles: a
// layering of known wavelength and amplitude is measured as that amplitude, a flat or
// merely graded profile as (near) zero, and the local order finds where layers are.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "experiments/layer_order.hpp"

using namespace chute::experiments;

namespace {

const ZGrid kGrid{0.0, 0.25, 200};  // 0 to 50 d
constexpr double kH = 40.0;

std::vector<double> profile(double (*f)(double)) {
  std::vector<double> p(kGrid.count);
  for (std::size_t k = 0; k < kGrid.count; ++k) p[k] = f(kGrid.centre(k));
  return p;
}

LayerOrderOptions alpha6() {
  LayerOrderOptions o;
  o.alpha = 6.0;
  return o;
}

}  // namespace

TEST_CASE("layer order: a layering of wavelength (1 + alpha) d is measured by its amplitude",
          "[observables][layer_order]") {
  const auto p = profile([](double z) { return 0.5 + 0.3 * std::sin(2.0 * std::numbers::pi * z / 7.0); });
  const LayerOrder o = layer_order(kGrid, p, kH, alpha6());
  CHECK(o.order == Approx(0.3).epsilon(0.05));
  CHECK(o.wavelength == Approx(7.0).epsilon(0.03));
  // Locally the same amplitude through the bulk, nothing outside it.
  for (std::size_t k = 0; k < kGrid.count; ++k) {
    const double z = kGrid.centre(k);
    if (z > 0.15 * kH + 4.0 && z < 0.85 * kH - 4.0) CHECK(o.local[k] == Approx(0.3).epsilon(0.08));
    if (z < 0.15 * kH || z > 0.85 * kH) CHECK(std::isnan(o.local[k]));
  }
  // Another amplitude, another wavelength within the searched range.
  const auto q = profile([](double z) { return 0.4 + 0.1 * std::cos(2.0 * std::numbers::pi * z / 8.0); });
  const LayerOrder oq = layer_order(kGrid, q, kH, alpha6());
  CHECK(oq.order == Approx(0.1).epsilon(0.06));
  CHECK(oq.wavelength == Approx(8.0).epsilon(0.04));
}

TEST_CASE("layer order: a flat profile, a gradient and a coarse-over-fine step are not layers",
          "[observables][layer_order]") {
  CHECK(layer_order(kGrid, profile([](double) { return 0.7; }), kH, alpha6()).order ==
        Approx(0.0).margin(1e-12));
  CHECK(layer_order(kGrid, profile([](double z) { return 0.2 + 0.015 * z; }), kH, alpha6()).order <
        1e-3);
  // One sharp 0-to-1 step in mid-bulk (a stacked start's interface, at its sharpest) reads
  // as a weak order, far below pure layers of that contrast (2/pi).
  const auto step = layer_order(kGrid, profile([](double z) { return z < 20.0 ? 0.0 : 1.0; }), kH,
                                alpha6());
  CHECK(step.order < 0.2);
  const auto layers = layer_order(
      kGrid, profile([](double z) { return std::fmod(z, 7.0) < 3.5 ? 0.0 : 1.0; }), kH, alpha6());
  CHECK(layers.order == Approx(2.0 / std::numbers::pi).epsilon(0.08));
  // Too few bins in the bulk: undefined.
  CHECK(std::isnan(layer_order(kGrid, profile([](double) { return 0.5; }), 2.0, alpha6()).order));
}

TEST_CASE("layer order: the local order finds layers in the lower half only",
          "[observables][layer_order]") {
  const auto p = profile([](double z) {
    return z < 20.0 ? 0.5 + 0.4 * std::sin(2.0 * std::numbers::pi * z / 7.0) : 0.5;
  });
  const LayerOrder o = layer_order(kGrid, p, kH, alpha6());
  const auto at = [&](double z) { return o.local[static_cast<std::size_t>(z / 0.25)]; };
  CHECK(at(12.0) > 0.3);
  CHECK(at(30.0) < 0.05);
}
