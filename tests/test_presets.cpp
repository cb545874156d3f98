// Presets: names, the paper's values and their dependence on alpha, validity, precedence.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>

#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/presets.hpp"

using namespace chute;
using Catch::Matchers::Contains;
using provenance::Manifest;
using provenance::parse_manifest;

namespace {

Manifest with_preset(const std::string& preset, const std::string& rest = "") {
  return parse_manifest("preset = \"" + preset + "\"\n" + rest, preset + ".toml");
}

// Mobile particles of a settled pile at packing 0.6: the resting volume split by f_c
// between fine (volume pi/6) and coarse (alpha^3 pi/6) spheres.
double estimated_mobile_particles(const Manifest& m) {
  const double solid = m.geometry.length * m.geometry.width * m.geometry.resting_height * 0.6;
  const double v_fine = std::numbers::pi / 6.0;
  const double fc = m.particles.coarse_mass_fraction;
  const double a3 = std::pow(m.particles.alpha, 3);
  return solid * (1.0 - fc) / v_fine + solid * fc / (a3 * v_fine);
}

}  // namespace

TEST_CASE("the known presets are demo, paper and tiny", "[presets]") {
  CHECK(provenance::preset_names() == std::vector<std::string>{"demo", "paper", "tiny"});
  for (const auto& n : provenance::preset_names()) {
    CHECK(provenance::is_preset(n));
    CHECK_FALSE(provenance::preset_summary(n).empty());
  }
  CHECK_FALSE(provenance::is_preset("Paper"));
  CHECK_THROWS_WITH(provenance::preset_overrides("nope", 2.0),
                    Contains("demo") && Contains("paper") && Contains("tiny"));
}

TEST_CASE("an unknown preset names the file and lists the known ones", "[presets]") {
  try {
    parse_manifest("\npreset = \"papr\"\n", "x.toml");
    FAIL("accepted preset papr");
  } catch (const provenance::ManifestError& e) {
    CHECK_THAT(std::string(e.what()), Contains("x.toml:2:1: preset: unknown preset \"papr\"") &&
                                          Contains("known: demo, paper, tiny"));
  }
}

TEST_CASE("an empty preset name is an error, not the absence of a preset", "[presets]") {
  CHECK_THROWS_WITH(parse_manifest("preset = \"\"\n", "e.toml"),
                    Contains("e.toml:1:1: preset: unknown preset \"\""));
}

TEST_CASE("the paper preset holds the paper's values", "[presets]") {
  const Manifest m = with_preset("paper");
  CHECK(m.geometry.length == 50.0);  // alpha 2 (the default)
  CHECK(m.geometry.width == 50.0);
  CHECK(m.geometry.resting_height == 100.0);
  CHECK(m.geometry.base_coarse_coverage == 0.28);
  CHECK(m.particles.size_spread == 0.10);
  // k = 3.8e5 m g/d with m = pi/6: 2e5 in units of (density 1) g d^2.
  CHECK(m.contact.k_n == 2.0e5);
  CHECK(3.8e5 * std::numbers::pi / 6.0 == Approx(m.contact.k_n).epsilon(0.01));
  CHECK(m.contact.restitution == 0.9);
  CHECK(m.contact.friction == 0.5);
  CHECK(m.contact.k_t_ratio == 2.0 / 7.0);
  CHECK(m.contact.tangential_damping == 0.0);
  CHECK(m.run.angle_deg == 22.0);
  CHECK(m.run.dt == 5.0e-5);
  CHECK(m.run.duration == 2.0e4);
  CHECK(m.output.profile_every == 200.0);
  CHECK(m.output.average_window == 2000.0);
  CHECK(m.output.bin_width == 0.01);
  CHECK(m.run.checkpoint_every > 0.0);
}

TEST_CASE("the paper's base length follows alpha, read from the manifest", "[presets]") {
  CHECK(with_preset("paper", "[particles]\nalpha = 2\n").geometry.length == 50.0);
  CHECK(with_preset("paper", "[particles]\nalpha = 4\n").geometry.length == 50.0);
  CHECK(with_preset("paper", "[particles]\nalpha = 6\n").geometry.length == 100.0);
  CHECK(with_preset("paper", "[particles]\nalpha = 8\n").geometry.length == 100.0);
  CHECK(with_preset("paper", "[particles]\nalpha = 6\n").geometry.width == 50.0);
  // The manifest's own length still wins over the preset's choice.
  CHECK(with_preset("paper", "[particles]\nalpha = 6\n[geometry]\nlength = 70\n").geometry.length ==
        70.0);
}

TEST_CASE("every preset entry is a valid key and value", "[presets]") {
  for (const auto& name : provenance::preset_names()) {
    for (double alpha : {1.0, 2.0, 4.0, 6.0, 8.0}) {
      for (const auto& e : provenance::preset_overrides(name, alpha)) {
        INFO(name << " " << e.key);
        REQUIRE(provenance::find_key(e.key) != nullptr);
        Manifest scratch;
        CHECK(provenance::set_value(scratch, e.key, e.value).empty());
      }
    }
  }
  for (const char* alpha : {"2", "4", "6", "8"})
    CHECK_NOTHROW(with_preset("paper", std::string("[particles]\nalpha = ") + alpha + "\n"));
  CHECK_NOTHROW(with_preset("demo"));
  CHECK_NOTHROW(with_preset("tiny"));
}

TEST_CASE("demo and tiny have the sizes they promise", "[presets]") {
  const Manifest demo = with_preset("demo");
  CHECK(demo.particles.alpha == 2.0);
  CHECK(demo.particles.coarse_mass_fraction == 0.5);
  CHECK(demo.initial.layout == "mixed");
  CHECK(demo.output.profile_every == 5.0);
  CHECK(demo.output.average_window == 100.0);
  // Long enough for the 25-degree flow to become steady (~250 tau, measured) before the
  // window opens, short enough for 10 minutes on two cores at ~1e7 particle-steps/s:
  // steps x particles <= 6e9.
  CHECK(demo.run.duration - demo.output.average_window >= 250.0);
  CHECK(demo.run.duration / demo.run.dt * estimated_mobile_particles(demo) <= 6e9);
  const double n_demo = estimated_mobile_particles(demo);
  CHECK(n_demo > 1000);
  CHECK(n_demo < 3000);
  CHECK(demo.run.dt <= provenance::stability_limit(demo).dt_max);

  const Manifest tiny = with_preset("tiny");
  CHECK(tiny.particles.alpha == 2.0);
  CHECK(tiny.run.duration == 1.0);
  const double n_tiny = estimated_mobile_particles(tiny);
  CHECK(n_tiny > 100);
  CHECK(n_tiny < 500);
}

TEST_CASE("manifest keys override preset values", "[presets]") {
  const Manifest m = with_preset("demo", "[run]\nduration = 5\n[contact]\nfriction = 0.3\n");
  CHECK(m.run.duration == 5.0);
  CHECK(m.contact.friction == 0.3);
  CHECK(m.geometry.length == with_preset("demo").geometry.length);
}
