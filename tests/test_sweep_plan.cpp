// provenance/sweep: value lists and ranges, and the per-point manifests.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "provenance/manifest/canonical.hpp"
#include "provenance/batch/sweep.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute::provenance;
using Catch::Matchers::Contains;

TEST_CASE("sweep values: lists, inclusive ranges without drift, and clear errors", "[sweep]") {
  REQUIRE(parse_sweep_values("2,4", "--alpha") == std::vector<double>{2.0, 4.0});
  REQUIRE(parse_sweep_values("0.1:0.9:0.1", "--fc") ==
          std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9});
  REQUIRE(parse_sweep_values("2:8:2,10", "--alpha") == std::vector<double>{2, 4, 6, 8, 10});
  REQUIRE(parse_sweep_values("0.3:0.3:0.1", "--fc") == std::vector<double>{0.3});
  REQUIRE_THROWS_WITH(parse_sweep_values("2,x", "--alpha"),
                      Contains("--alpha \"2,x\": \"x\" is not a number"));
  REQUIRE_THROWS_WITH(parse_sweep_values("0.9:0.1:0.1", "--fc"), Contains("STOP >= START"));
  REQUIRE_THROWS_WITH(parse_sweep_values("0:1:0", "--fc"), Contains("STEP > 0"));
  REQUIRE_THROWS_WITH(parse_sweep_values("0:1", "--fc"), Contains("START:STOP:STEP"));
  REQUIRE_THROWS_WITH(parse_sweep_values("", "--fc"), Contains("no value"));
}

TEST_CASE("sweep points re-resolve the preset per alpha and name the point in errors", "[sweep]") {
  chute::test::ScratchDir dir;
  const auto file = dir.path() / "paper.toml";
  std::ofstream(file) << "preset = \"paper\"\n[particles]\nalpha = 2.0\nseed = 3\n";
  const auto points = plan_sweep(file, {2.0, 6.0}, {0.3, 0.7});
  REQUIRE(points.size() == 4);
  REQUIRE(points[0].manifest.particles.coarse_mass_fraction == 0.3);
  REQUIRE(points[0].manifest.geometry.length == 50.0);   // the paper's box for alpha 2 ...
  REQUIRE(points[2].manifest.geometry.length == 100.0);  // ... and for alpha 6
  REQUIRE(points[3].manifest.particles.alpha == 6.0);
  REQUIRE(points[3].manifest.particles.seed == 3);
  REQUIRE(points[3].run_id == manifest_run_id(points[3].manifest));
  // A point's manifest is what `chute run` of its resolved TOML gives: the same id.
  REQUIRE(manifest_run_id(parse_manifest(describe(points[1].manifest), "p.toml")) ==
          points[1].run_id);

  const auto tiny = dir.path() / "tiny.toml";
  std::ofstream(tiny) << "preset = \"tiny\"\n";
  REQUIRE_THROWS_WITH(
      plan_sweep(tiny, {2.0, 4.0}, {0.5}),
      Contains("tiny.toml (sweep point alpha=4, f_c=0.5)") && Contains("geometry.length"));
  REQUIRE_THROWS_WITH(plan_sweep(tiny, {0.5}, {0.5}), Contains("--alpha 0.5: particles.alpha"));
  REQUIRE_THROWS_WITH(plan_sweep(tiny, {2.0}, {1.5}), Contains("--fc 1.5"));
}

TEST_CASE("a sweep refuses a data-file start, whose composition it cannot vary", "[sweep]") {
  chute::test::ScratchDir dir;
  const auto file = dir.path() / "from_data.toml";
  std::ofstream(file) << "preset = \"tiny\"\n[initial]\nlammps_data = \"pile.data\"\n";
  REQUIRE_THROWS_WITH(plan_sweep(file, {2.0}, {0.5}),
                      Catch::Contains("from_data.toml") && Catch::Contains("initial.lammps_data"));
}
