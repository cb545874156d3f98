// The burst catalogue (experiments/burst_catalogue.hpp) on synthetic series with known
// bursts: the kinetic energy and the flow height rise together and relax, the layers'
// order falls first in the lower half; onsets, peaks, ends, the checkpoint before each,
// the waiting times and their CV come out as built. An energy excursion without
// swelling, and a still-accelerating series, give no burst.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "experiments/burst_catalogue.hpp"

using namespace chute::experiments;

namespace {

constexpr double kDt = 0.5;  // sample interval of both series
const std::vector<double> kBurstAt = {300.0, 700.0, 1000.0, 1500.0};

double bump(double t, double centre, double width) {
  const double u = (t - centre) / width;
  return std::exp(-0.5 * u * u);
}

double activity(double t) {
  double a = 0.0;
  for (double c : kBurstAt) a += bump(t, c, 6.0);
  return a;
}

std::vector<KineticEnergySample> energy(bool with_bursts) {
  std::vector<KineticEnergySample> e;
  for (int i = 0; i <= 4000; ++i) {
    KineticEnergySample s;
    s.step = static_cast<std::uint64_t>(i) * 1000;
    s.time = kDt * i;
    s.translational = 1000.0 * (1.0 + (with_bursts ? 9.0 * activity(s.time) : 0.0));
    e.push_back(s);
  }
  return e;
}

// Profiles every 0.5: H swells by 2 d in a burst (or not); phi_c layered with wavelength
// 7 d, its layers in the lower half losing their order first (a little before the peak).
std::vector<TimedProfile> profiles(bool swell) {
  std::vector<TimedProfile> out;
  const ZGrid grid{0.0, 0.25, 200};
  for (int i = 0; i <= 4000; ++i) {
    TimedProfile p;
    p.step = static_cast<std::uint64_t>(i) * 1000;
    p.time = kDt * i;
    p.segregation.flow_height = 40.0 + (swell ? 2.0 * activity(p.time) : 0.0);
    p.profile.grid = grid;
    p.profile.phi_c.resize(grid.count);
    double lower = 1.0, upper = 1.0;  // the layers' amplitude factors
    for (double c : kBurstAt) {
      lower -= 0.9 * bump(p.time, c - 3.0, 5.0);
      upper -= 0.9 * bump(p.time, c + 1.0, 5.0);
    }
    for (std::size_t k = 0; k < grid.count; ++k) {
      const double z = grid.centre(k);
      const double a = 0.3 * (z < 20.0 ? lower : upper);
      p.profile.phi_c[k] = 0.5 + a * std::sin(2.0 * std::numbers::pi * z / 7.0);
    }
    out.push_back(p);
  }
  return out;
}

CatalogueOptions options() {
  CatalogueOptions o;
  o.energy.baseline_window = 200.0;
  o.order.alpha = 6.0;
  return o;
}

}  // namespace

TEST_CASE("catalogue: bursts of energy and swelling are found with their anatomy",
          "[observables][burst_catalogue]") {
  std::vector<std::pair<std::uint64_t, double>> checkpoints;
  for (int k = 0; k <= 200; ++k) checkpoints.emplace_back(k * 20000, 10.0 * k);  // every 10
  const BurstCatalogue c = catalogue_bursts(energy(true), profiles(true), checkpoints, options());
  REQUIRE(c.bursts.size() == kBurstAt.size());
  for (std::size_t k = 0; k < c.bursts.size(); ++k) {
    INFO("burst " << k);
    const CataloguedBurst& b = c.bursts[k];
    CHECK(b.burst.peak_time == Approx(kBurstAt[k]));
    // The energy is above 1.5x its baseline while 9 bump > 0.5: |t - c| < 2.76 sigma.
    const double half = 6.0 * std::sqrt(2.0 * std::log(18.0));
    CHECK(b.burst.start_time == Approx(kBurstAt[k] - half).margin(kDt));
    CHECK(b.burst.end_time == Approx(kBurstAt[k] + half).margin(kDt));
    CHECK(b.peak_over_baseline == Approx(10.0).epsilon(0.01));
    CHECK(b.swelling == Approx(2.0 - 2.0 * std::exp(-0.5 * half * half / 36.0)).epsilon(0.02));
    CHECK(b.recovery_time == Approx(half).margin(kDt));
    // The order: ~0.3 before and after, far less at the peak.
    CHECK(b.order_before == Approx(0.3).epsilon(0.1));
    CHECK(b.order_after == Approx(0.3).epsilon(0.1));
    CHECK(b.order_peak < 0.2);
    // It fell first in the lower half.
    REQUIRE(std::isfinite(b.onset_height));
    CHECK(b.onset_height < 20.0);
    // The latest checkpoint at or before the start.
    REQUIRE(b.checkpoint_step);
    CHECK(b.checkpoint_time == std::floor(b.burst.start_time / 10.0) * 10.0);
    CHECK(*b.checkpoint_step <= b.burst.start_step);
  }
  // Waiting times 400, 300, 500: mean 400, CV = 100 / 400.
  REQUIRE(c.statistics.waiting_times.size() == 3);
  CHECK(c.statistics.waiting_times[0] == Approx(400.0));
  CHECK(c.statistics.mean_wait == Approx(400.0));
  CHECK(c.statistics.cv == Approx(0.25));
}

TEST_CASE("catalogue: no swelling, or a still-accelerating flow, is no burst",
          "[observables][burst_catalogue]") {
  CHECK(catalogue_bursts(energy(true), profiles(false), {}, options()).bursts.empty());
  std::vector<KineticEnergySample> accelerating = energy(false);
  for (auto& s : accelerating) s.translational *= std::exp(s.time / 300.0);
  CHECK(catalogue_bursts(accelerating, profiles(true), {}, options()).bursts.empty());
}

TEST_CASE("catalogue: waiting-time statistics of periodic and irregular starts",
          "[observables][burst_catalogue]") {
  const auto periodic = burst_statistics({100.0, 200.0, 300.0, 400.0});
  CHECK(periodic.mean_wait == Approx(100.0));
  CHECK(periodic.cv == Approx(0.0).margin(1e-12));
  const auto two = burst_statistics({5.0, 12.0});
  CHECK(two.mean_wait == Approx(7.0));
  CHECK(std::isnan(two.cv));  // one wait has no spread
  CHECK(burst_statistics({}).count == 0);
}
