// The manifest in the terms of experiments/ (provenance/manifest/manifest_adapters.hpp): each
// option struct gets the manifest's values, so a run, export-lammps and the tests build,
// settle and tilt the same chute.
#include <catch2/catch.hpp>

#include "experiments/chute_setup.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/manifest_adapters.hpp"

using namespace chute;

TEST_CASE("the manifest's adapters carry its values into experiments' options",
          "[manifest][adapters]") {
  const provenance::Manifest m = provenance::parse_manifest(
      "preset = \"tiny\"\n[particles]\nalpha = 3.0\nseed = 7\n[initial]\nlayout = "
      "\"mixed\"\n[run]\nangle_deg = 24.5\nsettle_kinetic_energy = 2e-4\n[geometry]\nlength = "
      "12.0\nwidth = 10.0\n",
      "adapters.toml");

  const experiments::PileSpec pile = provenance::pile_spec(m);
  CHECK(pile.alpha == 3.0);
  CHECK(pile.seed == 7);
  CHECK(pile.length == 12.0);
  CHECK(pile.layout == experiments::Layout::mixed);

  const experiments::ChuteModel model = provenance::chute_model(m);
  CHECK(model.dt == m.run.dt);
  CHECK(model.angle_deg == 24.5);
  CHECK(model.contact.k_n == m.contact.k_n);
  const core::SimulationParams tilted = provenance::simulation_params(m, true);
  CHECK(tilted.gravity.x() == experiments::chute_gravity(24.5).x());
  CHECK(provenance::simulation_params(m, false).gravity.z() == -1.0);

  const experiments::SettleSpec settle = provenance::settle_spec(m);
  CHECK(settle.dt == m.run.dt);
  CHECK(settle.max_time == m.run.settle_max_time);
  CHECK(settle.kinetic_energy == 2e-4);
  CHECK(experiments::settle_max_steps(settle) ==
        static_cast<std::uint64_t>(std::llround(m.run.settle_max_time / m.run.dt)));

  const experiments::ProfileGrid grid = provenance::profile_grid(m);
  CHECK(grid.z_max == 1.8 * m.geometry.resting_height + 2.0 * 3.0 + 5.0);
  CHECK(grid.bin_width == m.output.bin_width);

  const experiments::SummaryOptions so = provenance::summary_options(m);
  CHECK(so.average_window == m.output.average_window);
  CHECK(so.bagnold.angle_deg == 24.5);
  CHECK(so.bursts.factor == m.output.burst_factor);
}

TEST_CASE("an unset settling threshold is experiments' settled criterion", "[manifest][adapters]") {
  CHECK(provenance::Manifest{}.run.settle_kinetic_energy == experiments::kSettledKineticEnergy);
  CHECK(experiments::SettleSpec{}.kinetic_energy == experiments::kSettledKineticEnergy);
}
