// A real chute: a monodisperse pile at 22 degrees flows steadily with the dense-flow
// packing and a Bagnold velocity profile (Silbert et al. 2001), and a settled bidisperse
// pile packs near 0.6. Slow (minutes): tagged [slow], run by CI as its own CTest entry.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/simulation.hpp"
#include "experiments/bagnold.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/observables_average.hpp"
#include "experiments/observables_segregation.hpp"
#include "experiments/profiles.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/manifest_adapters.hpp"

using namespace chute;

namespace {

// Softer contacts than the paper (k_n 2e4, dt 1.5e-4) keep the test to minutes; at this
// stiffness the overlaps stay below 1 % of d, still the rigid-particle regime.
provenance::Manifest soft_manifest() {
  provenance::Manifest m;
  m.contact.k_n = 2.0e4;
  m.run.dt = 1.5e-4;
  m.run.settle_max_time = 30.0;
  return m;
}

double mean_over(const std::vector<double>& f, const experiments::ZGrid& g, double lo, double hi) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < g.count; ++k)
    if (g.centre(k) >= lo && g.centre(k) <= hi && std::isfinite(f[k])) {
      sum += f[k];
      ++n;
    }
  return n ? sum / n : NAN;
}

}  // namespace

TEST_CASE("a monodisperse chute at 22 degrees flows with bulk phi 0.55-0.60 and a Bagnold profile",
          "[slow][flow]") {
  provenance::Manifest m = soft_manifest();
  m.particles.alpha = 1.0;
  m.particles.coarse_mass_fraction = 0.0;
  m.geometry.length = 10.0;
  m.geometry.width = 10.0;
  m.geometry.resting_height = 20.0;
  m.geometry.base_coarse_coverage = 0.0;
  experiments::Pile pile = experiments::build_pile(provenance::pile_spec(m));
  const std::uint64_t mobile = pile.blocks.fine + pile.blocks.coarse;
  core::Simulation sim(pile.state, provenance::simulation_params(m, false));
  sim.evaluate_forces();
  experiments::settle(sim, provenance::settle_spec(m), mobile);
  sim.set_params(provenance::simulation_params(m, true));

  // Flow to a steady state, then average profiles over the last stretch.
  const auto steps = [&](double t) {
    return static_cast<std::uint64_t>(std::llround(t / m.run.dt));
  };
  sim.advance(steps(150.0));
  experiments::ProfileGrid grid;
  grid.z_max = 40.0;
  grid.bin_width = 0.05;
  grid.variance_bin_width = 1.0;
  experiments::ProfileAccumulator acc;
  for (int k = 0; k < 20; ++k) {
    sim.advance(steps(2.0));
    const core::State st = sim.state();
    acc.add(experiments::compute_profile(st.particles, st.box, grid));
  }
  const experiments::Profile mean = acc.mean();
  const double h = experiments::flow_height(mean);
  INFO("flow height " << h);
  REQUIRE(h > 15.0);
  // bulk: away from the base layer and the dilute surface
  const double phi_bulk = mean_over(mean.phi, mean.grid, 0.25 * h, 0.75 * h);
  INFO("bulk phi " << phi_bulk);
  CHECK(phi_bulk > 0.55);
  CHECK(phi_bulk < 0.60);
  experiments::BagnoldOptions bo;
  bo.angle_deg = 22.0;
  const auto fit = experiments::fit_bagnold(mean, h, bo);
  INFO("A_Bag " << fit.amplitude << " R^2 " << fit.r_squared);
  CHECK(fit.r_squared > 0.95);
  CHECK(fit.amplitude > 0.0);
}

TEST_CASE("a settled bidisperse pile packs near 0.6", "[slow][flow]") {
  provenance::Manifest m = soft_manifest();
  m.particles.alpha = 2.0;
  m.particles.coarse_mass_fraction = 0.5;
  m.geometry.length = 12.0;
  m.geometry.width = 10.0;
  m.geometry.resting_height = 14.0;
  experiments::Pile pile = experiments::build_pile(provenance::pile_spec(m));
  core::Simulation sim(pile.state, provenance::simulation_params(m, false));
  sim.evaluate_forces();
  const auto report =
      experiments::settle(sim, provenance::settle_spec(m), pile.blocks.fine + pile.blocks.coarse);
  CHECK(report.converged);
  const core::State st = sim.state();
  experiments::ProfileGrid grid;
  grid.z_max = 40.0;
  grid.bin_width = 0.05;
  const auto prof = experiments::compute_profile(st.particles, st.box, grid);
  const double h = experiments::flow_height(prof);
  INFO("resting height " << h);
  CHECK(h == Approx(pile.base_top + m.geometry.resting_height).margin(3.0));
  const double phi = mean_over(prof.phi, prof.grid, pile.base_top + 2.0, h - 3.0);
  INFO("settled phi " << phi);
  CHECK(phi > 0.55);
  CHECK(phi < 0.66);
}
