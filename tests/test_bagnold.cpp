// The Bagnold fit recovers A_Bag from synthetic profiles, clean and noisy.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "experiments/bagnold.hpp"

using namespace chute::experiments;

namespace {

// Deterministic noise in [-1, 1): splitmix64 of the index (no std::*_distribution, whose
// output differs between standard libraries).
double hash_noise(std::uint64_t k) {
  std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
}

}  // namespace

TEST_CASE("Bagnold scale and shape", "[observables][bagnold]") {
  BagnoldOptions o;
  o.phi0 = 0.581;
  o.angle_deg = 22.0;
  const double h = 50.0;
  CHECK(bagnold_scale(h, o) ==
        Approx(2.0 / 3.0 * std::sqrt(0.581 * h * h * h * std::sin(22.0 * std::numbers::pi / 180))));
  CHECK(bagnold_shape(0.0, h) == 0.0);
  CHECK(bagnold_shape(h, h) == 1.0);
  CHECK(bagnold_shape(0.5 * h, h) == Approx(1.0 - std::pow(0.5, 1.5)));
  CHECK(bagnold_shape(2 * h, h) == 1.0);
}

TEST_CASE("the Bagnold fit recovers A from a clean profile", "[observables][bagnold]") {
  BagnoldOptions o;
  const double h = 60.0, a = 0.1;
  std::vector<double> z, v;
  for (int k = 0; k < 7000; ++k) {
    z.push_back(0.005 + 0.01 * k);
    v.push_back(z.back() <= h ? a * bagnold_scale(h, o) * bagnold_shape(z.back(), h) : kNaN);
  }
  const BagnoldFit fit = fit_bagnold(z, v, h, o);
  CHECK(fit.amplitude == Approx(a).epsilon(1e-12));
  CHECK(fit.r_squared == Approx(1.0).epsilon(1e-12));
  CHECK(fit.residual_rms < 1e-10);
  CHECK(fit.points == 6000);
  CHECK(fit.fitted[3000] == Approx(v[3000]).epsilon(1e-12));
  CHECK(std::isnan(fit.fitted[6500]));
  CHECK(fit.flow_height == h);
}

TEST_CASE("the Bagnold fit recovers A from a noisy profile", "[observables][bagnold]") {
  BagnoldOptions o;
  o.angle_deg = 24.0;
  o.phi0 = 0.6;
  const double h = 40.0, a = 0.085;
  const double surface = a * bagnold_scale(h, o);
  std::vector<double> z, v;
  for (int k = 0; k < 4000; ++k) {
    z.push_back(0.005 + 0.01 * k);
    // 3% of the surface speed, uncorrelated between bins.
    v.push_back(surface * bagnold_shape(z.back(), h) + 0.03 * surface * hash_noise(k));
  }
  const BagnoldFit fit = fit_bagnold(z, v, h, o);
  // With N = 4000 points the standard error of A is ~ 0.03 / sqrt(3 N / 3) ~ 0.05%.
  CHECK(fit.amplitude == Approx(a).epsilon(2e-3));
  CHECK(fit.r_squared > 0.99);
  CHECK(fit.r_squared < 1.0);
  // Uniform noise of half-width 0.03 s has RMS 0.03 s / sqrt 3.
  CHECK(fit.residual_rms == Approx(0.03 * surface / std::sqrt(3.0)).epsilon(0.05));

  // Fitting only the lower 80 % (the paper's plots leave the surface out) still works.
  BagnoldOptions lower = o;
  lower.z_max_fraction = 0.8;
  const BagnoldFit part = fit_bagnold(z, v, h, lower);
  CHECK(part.points == 3200);
  CHECK(part.amplitude == Approx(a).epsilon(3e-3));
}

TEST_CASE("the Bagnold fit rejects unusable input", "[observables][bagnold]") {
  BagnoldOptions o;
  CHECK_THROWS_AS(fit_bagnold({0.1, 0.2}, {1.0, 2.0}, 0.0, o), std::invalid_argument);
  CHECK_THROWS_AS(fit_bagnold({0.1}, {1.0}, 5.0, o), std::invalid_argument);
  CHECK_THROWS_AS(fit_bagnold({0.1, 0.2}, {1.0}, 5.0, o), std::invalid_argument);
}
