// Steady state as an observable: the fitted relative change of the kinetic energy and of H
// across the averaging window, each within its tolerance (experiments/observables_steady).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "experiments/observables_steady.hpp"
#include "experiments/observables_summary.hpp"

using namespace chute::experiments;

namespace {

// Kinetic energy every 0.1 from 0 to `end`: `level(t)` plus an alternating +-1 % ripple
// (what a steady flow's fluctuations look like to a linear fit: no trend).
std::vector<KineticEnergySample> energy(double end, double (*level)(double)) {
  std::vector<KineticEnergySample> e;
  for (int k = 0; k * 0.1 <= end + 1e-9; ++k) {
    KineticEnergySample s;
    s.step = static_cast<std::uint64_t>(k);
    s.time = k * 0.1;
    s.translational = level(s.time) * (k % 2 == 0 ? 1.01 : 0.99);
    e.push_back(s);
  }
  return e;
}

std::vector<TimedProfile> heights(double end, double (*h)(double)) {
  std::vector<TimedProfile> p;
  for (int k = 0; k * 5.0 <= end + 1e-9; ++k) {
    TimedProfile s;
    s.time = k * 5.0;
    s.segregation.flow_height = h(s.time);
    p.push_back(s);
  }
  return p;
}

}  // namespace

TEST_CASE("a linear trend recovers slope, mean and relative change", "[observables][steady]") {
  std::vector<double> t, y;
  for (int k = 0; k <= 10; ++k) {
    t.push_back(100.0 + k);  // times far from 0: the fit is centred
    y.push_back(2.0 + 0.5 * k);
  }
  y.push_back(NAN);  // skipped, as is its time
  t.push_back(111.0);
  const LinearTrend f = linear_trend(t, y, 10.0);
  CHECK(f.samples == 11);
  CHECK(f.slope == Approx(0.5).epsilon(1e-12));
  CHECK(f.mean == Approx(4.5).epsilon(1e-12));
  CHECK(f.change == Approx(0.5 * 10.0 / 4.5).epsilon(1e-12));
  const LinearTrend two = linear_trend({1.0, 2.0}, {3.0, 4.0}, 1.0);
  CHECK(two.samples == 2);
  CHECK(std::isnan(two.change));
}

TEST_CASE("a steady window passes, and a rising energy or a drifting H fails",
          "[observables][steady]") {
  const AveragingWindow window = AveragingWindow::from_time(200.0, 50.0, 1.5e-4);
  const SteadyOptions o;
  auto flat = [](double) { return 1000.0; };
  auto h20 = [](double) { return 20.0; };
  // A start-up transient before the window (energy from 0) does not count.
  auto start_up_then_flat = [](double t) { return t < 100.0 ? 10.0 * t : 1000.0; };
  const SteadyState steady =
      steady_state(heights(200.0, h20), energy(200.0, start_up_then_flat), window, 50.0, o);
  CHECK(steady.steady);
  CHECK(std::abs(steady.kinetic_energy.change) < 0.01);
  CHECK(steady.kinetic_energy.samples == 500);  // 150 < t <= 200 every 0.1
  CHECK(steady.flow_height.samples == 10);
  CHECK(steady.flow_height.change == 0.0);
  CHECK(steady.span == 50.0);
  CHECK(steady.kinetic_energy_tolerance == 0.05);
  CHECK(steady.flow_height_tolerance == 0.01);

  // The old demo's acceleration: +4 % per 20 tau is +10 % across a 50 tau window.
  auto accelerating = [](double t) { return 1000.0 * (1.0 + 0.002 * (t - 150.0)); };
  const SteadyState rising =
      steady_state(heights(200.0, h20), energy(200.0, accelerating), window, 50.0, o);
  CHECK_FALSE(rising.steady);
  CHECK(rising.kinetic_energy.change == Approx(0.1 / 1.05).epsilon(0.02));

  // A pile that dilates by 2 % across the window is not steady either.
  auto dilating = [](double t) { return 20.0 * (1.0 + 0.0004 * (t - 150.0)); };
  const SteadyState thinning =
      steady_state(heights(200.0, dilating), energy(200.0, flat), window, 50.0, o);
  CHECK_FALSE(thinning.steady);
  CHECK(thinning.flow_height.change == Approx(0.02 / 1.011).epsilon(0.05));

  // Without kinetic-energy samples the flow is not shown steady.
  const SteadyState blind = steady_state(heights(200.0, h20), {}, window, 50.0, o);
  CHECK_FALSE(blind.steady);
  CHECK(std::isnan(blind.kinetic_energy.change));
}

TEST_CASE("the run summary carries the steady-state test of its window", "[observables][steady]") {
  std::vector<TimedProfile> samples = heights(200.0, [](double) { return 20.0; });
  for (auto& s : samples) {
    s.profile = Profile::empty(ZGrid{0.0, 1.0, 30}, ZGrid{0.0, 5.0, 6});
    for (std::size_t k = 0; k < 20; ++k) s.profile.phi[k] = 0.6;
  }
  SummaryOptions o;
  o.average_window = 50.0;
  o.dt = 1.5e-4;
  const RunSummary s = summarize(samples, energy(200.0, [](double) { return 500.0; }), o);
  CHECK(s.samples == 10);
  CHECK(s.steady.steady);
  CHECK(s.steady.span == 50.0);
}
