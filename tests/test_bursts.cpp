// Burst detection: injected bursts are found with their start, peak, end and change in H;
// a stationary series has none.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "experiments/bursts.hpp"

using namespace chute::experiments;

namespace {

double hash_noise(std::uint64_t k) {  // splitmix64 -> [-1, 1)
  std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
}

// A flowing pile's kinetic energy: 1000 +- 15 %, sampled every 0.5 time units.
std::vector<KineticEnergySample> stationary(std::size_t n) {
  std::vector<KineticEnergySample> e(n);
  for (std::size_t i = 0; i < n; ++i) {
    e[i].step = 10000 * i;
    e[i].time = 0.5 * static_cast<double>(i);
    e[i].translational = 900.0 * (1.0 + 0.15 * hash_noise(i));
    e[i].rotational = 100.0;
  }
  return e;
}

double bump(double t, double centre, double width) {
  const double u = (t - centre) / width;
  return std::exp(-0.5 * u * u);
}

}  // namespace

TEST_CASE("running median matches a direct median", "[observables][bursts]") {
  std::vector<double> t, v;
  for (int i = 0; i < 300; ++i) {
    t.push_back(0.1 * i + (i > 150 ? 3.0 : 0.0));  // a gap in time
    v.push_back(std::round(10 * hash_noise(i)));   // many ties
  }
  const double window = 2.35;
  const auto m = running_median(t, v, window);
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::vector<double> w;
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (std::abs(t[j] - t[i]) <= window / 2) w.push_back(v[j]);
    }
    std::sort(w.begin(), w.end());
    const double direct =
        w.size() % 2 == 1 ? w[w.size() / 2] : 0.5 * (w[w.size() / 2 - 1] + w[w.size() / 2]);
    CHECK(m[i] == direct);
  }
}

TEST_CASE("interpolation of the flow height series", "[observables][bursts]") {
  const std::vector<double> t = {0.0, 10.0, 20.0}, h = {50.0, 60.0, 40.0};
  CHECK(interpolate(t, h, 5.0) == Approx(55.0));
  CHECK(interpolate(t, h, 15.0) == Approx(50.0));
  CHECK(interpolate(t, h, -1.0) == 50.0);
  CHECK(interpolate(t, h, 99.0) == 40.0);
  CHECK(std::isnan(interpolate({}, {}, 1.0)));
}

TEST_CASE("a stationary kinetic energy has no bursts", "[observables][bursts]") {
  const auto e = stationary(20000);
  BurstOptions o;
  o.baseline_window = 200.0;
  CHECK(detect_bursts(e, {}, {}, o).empty());
  // Even a tighter threshold stays quiet: +-15 % noise never reaches 1.5 x the median.
  o.factor = 1.5;
  o.release_factor = 1.2;
  CHECK(detect_bursts(e, {}, {}, o).empty());
}

TEST_CASE("a flow still accelerating at the end of the run has no bursts",
          "[observables][bursts]") {
  // A short run stopped while the pile speeds up: KE ~ t^2 ends far above its median.
  std::vector<KineticEnergySample> e(400);
  for (std::size_t i = 0; i < e.size(); ++i) {
    e[i].step = i;
    e[i].time = 0.025 * static_cast<double>(i);
    e[i].translational = 50.0 * e[i].time * e[i].time * (1.0 + 0.05 * hash_noise(i));
  }
  BurstOptions o;
  // The window (500) spans the whole series, whose median is KE(t = 5): the end is 4x it.
  std::vector<double> totals;
  for (const auto& x : e) totals.push_back(x.total());
  std::nth_element(totals.begin(), totals.begin() + 200, totals.end());
  CHECK(e.back().total() > o.factor * totals[200]);
  CHECK(detect_bursts(e, {}, {}, o).empty());
  // Decelerating from an unsettled start is no burst either.
  std::reverse(e.begin(), e.end());
  for (std::size_t i = 0; i < e.size(); ++i) e[i].time = 0.025 * static_cast<double>(i);
  CHECK(detect_bursts(e, {}, {}, o).empty());
}

TEST_CASE("injected bursts are found with start, peak, end and change in H",
          "[observables][bursts]") {
  auto e = stationary(20000);  // t in [0, 10000)
  const double centres[3] = {2000.0, 5000.25, 8000.0};
  const double width = 10.0;  // Gaussian sigma: bursts last ~ 60 time units
  for (auto& s : e) {
    for (double c : centres) s.translational += 8000.0 * bump(s.time, c, width);
  }
  // H: 50, swelling by 5 during each burst and settling 1 higher afterwards (a smooth
  // step, complete well inside the burst).
  std::vector<double> ht, h;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 5.0 * k;
    double value = 50.0;
    for (double c : centres) {
      value += 5.0 * bump(t, c, width) + 1.0 / (1.0 + std::exp(-(t - c) / 2.0));
    }
    ht.push_back(t);
    h.push_back(value);
  }
  BurstOptions o;
  o.baseline_window = 400.0;
  const auto bursts = detect_bursts(e, ht, h, o);
  REQUIRE(bursts.size() == 3);
  for (int b = 0; b < 3; ++b) {
    const Burst& x = bursts[b];
    CAPTURE(b, x.start_time, x.peak_time, x.end_time);
    // The top of a Gaussian of sigma 10 is flat enough for 15 % noise to move the
    // maximum by ~ sigma sqrt(2 x 135 / 8000) ~ 2 time units.
    CHECK(std::abs(x.peak_time - centres[b]) <= 3.0);
    CHECK(x.start_time < x.peak_time);
    CHECK(x.end_time > x.peak_time);
    // Release at 1.5 x baseline (1000): 8000 exp(-u^2/2) > 500 + noise => |u| < ~2.35.
    CHECK(x.peak_time - x.start_time == Approx(2.35 * width).margin(3.0));
    CHECK(x.end_time - x.peak_time == Approx(2.35 * width).margin(3.0));
    CHECK(x.peak_energy > 8000.0);
    CHECK(x.baseline_energy == Approx(1000.0).margin(60.0));
    CHECK(x.peak_step == static_cast<std::uint64_t>(std::llround(x.peak_time / 0.5)) * 10000);
    CHECK(x.delta_flow_height() == Approx(1.0).margin(0.1));
    CHECK(x.flow_height_max > 50.0 + b + 5.0);
    CHECK(x.flow_height_max < 50.0 + b + 6.0);
    // H at the start, linearly interpolated between samples 5 apart.
    CHECK(x.flow_height_start ==
          Approx(50.0 + b + 5.0 * bump(x.start_time, centres[b], width)).margin(0.1));
  }

  // A burst still going when the series ends is not (yet) a burst.
  std::vector<KineticEnergySample> cut(e.begin(), e.begin() + 16005);  // t < 8002, mid-burst
  const auto open = detect_bursts(cut, ht, h, o);
  CHECK(open.size() == 2);
  CHECK(open.back().peak_time == Approx(centres[1]).margin(3.0));

  // The start-up transient can be ignored.
  o.skip_until = 3000.0;
  CHECK(detect_bursts(e, ht, h, o).size() == 2);
  o.release_factor = 4.0;  // above factor: invalid
  CHECK_THROWS_AS(detect_bursts(e, ht, h, o), std::invalid_argument);
}
