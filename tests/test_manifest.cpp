// Manifest reading: defaults, kinds, ranges, cross-key rules, messages, overrides.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"

using namespace chute::provenance;
using Catch::Matchers::Contains;

namespace {

// The message of the ManifestError that parsing `text` as "m.toml" throws; fails the test
// if it parses.
std::string error_of(const std::string& text) {
  try {
    parse_manifest(text, "m.toml");
  } catch (const ManifestError& e) {
    return e.what();
  }
  FAIL("expected a ManifestError for:\n" << text);
  return {};
}

const char* kBriefExample = R"(
preset = "demo"
[particles]
alpha = 2.0
coarse_mass_fraction = 0.5
size_spread = 0.10
seed = 1
[geometry]
length = 20.0
width = 10.0
resting_height = 20.0
base_coarse_coverage = 0.28
[contact]
k_n = 2.0e5
restitution = 0.9
friction = 0.5
k_t_ratio = 0.2857142857142857
tangential_damping = 0.0
[run]
angle_deg = 22.0
dt = 5.0e-5
duration = 10.0
checkpoint_every = 2.0
[output]
profile_every = 1.0
)";

}  // namespace

TEST_CASE("an empty manifest is the defaults", "[manifest]") {
  const Manifest m = parse_manifest("", "empty.toml");
  const Manifest d;
  CHECK(canonical_text(m, BuildInfo{}) == canonical_text(d, BuildInfo{}));
  CHECK(m.preset.empty());
}

TEST_CASE("the example manifest reads with its values over the preset's", "[manifest]") {
  const Manifest m = parse_manifest(kBriefExample, "example.toml");
  CHECK(m.preset == "demo");
  CHECK(m.contact.k_n == 2.0e5);  // the file's, not the demo preset's 2e4
  CHECK(m.geometry.length == 20.0);
  CHECK(m.run.dt == 5.0e-5);
  CHECK(m.run.checkpoint_every == 2.0);
  CHECK(m.output.profile_every == 1.0);
  CHECK(m.output.average_window == 100.0);  // not in the file: the demo preset's
  CHECK(m.contact.k_t_ratio == 2.0 / 7.0);
}

TEST_CASE("an integer literal for a float key is that float", "[manifest]") {
  const Manifest a = parse_manifest("[geometry]\nlength = 12\n[run]\nduration = 3\n", "a.toml");
  CHECK(a.geometry.length == 12.0);
  CHECK(a.run.duration == 3.0);
  const Manifest neg = parse_manifest("[run]\nangle_deg = 0\n", "n.toml");
  CHECK(neg.run.angle_deg == 0.0);
}

TEST_CASE("an unknown key or section names the file, the line and the key", "[manifest]") {
  const std::string e = error_of("[run]\ndt = 5e-5\ndtt = 1.0\n");
  CHECK_THAT(e, Contains("m.toml:3:1"));
  CHECK_THAT(e, Contains("unknown key run.dtt"));
  CHECK_THAT(e, Contains("dt"));  // lists the known keys of [run]

  CHECK_THAT(error_of("[runn]\ndt = 1.0\n"), Contains("m.toml:1:") && Contains("unknown key runn"));
  CHECK_THAT(error_of("seed = 3\n"), Contains("unknown key seed"));
  CHECK_THAT(error_of("[run.sub]\nx = 1\n"), Contains("unknown key run.sub"));
  CHECK_THAT(error_of("run = 3\n"), Contains("run: expected a table"));
}

TEST_CASE("a wrong type names the key, the expectation and what was found", "[manifest]") {
  CHECK_THAT(error_of("[run]\ndt = \"abc\"\n"),
             Contains("m.toml:2:1: run.dt: expected a float > 0, got string \"abc\""));
  CHECK_THAT(error_of("[particles]\nseed = 1.5\n"),
             Contains("particles.seed: expected an integer in [0, 2^63), got float 1.5"));
  CHECK_THAT(error_of("[particles]\nseed = -1\n"),
             Contains("particles.seed") && Contains("got integer -1"));
  CHECK_THAT(error_of("[output]\nsnapshot_compress = 1\n"),
             Contains("output.snapshot_compress: expected a boolean, got integer 1"));
  CHECK_THAT(error_of("[geometry]\nwidth = [1, 2]\n"),
             Contains("geometry.width: expected a float > 0, got an array"));
  CHECK_THAT(error_of("preset = 3\n"), Contains("preset: expected a string"));
}

TEST_CASE("an out-of-range value names the key and the range", "[manifest]") {
  struct Case {
    const char* text;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"[particles]\nalpha = 0.5", "particles.alpha: expected a float >= 1, got float 0.5"},
      {"[particles]\ncoarse_mass_fraction = 1.5", "particles.coarse_mass_fraction: expected"},
      {"[particles]\nsize_spread = 0.5", "particles.size_spread: expected a float in [0, 0.5)"},
      {"[geometry]\nlength = -1", "geometry.length: expected a float > 0, got float -1"},
      {"[geometry]\nresting_height = 0", "geometry.resting_height: expected a float > 0"},
      {"[geometry]\nbase_coarse_coverage = 1.0", "geometry.base_coarse_coverage: expected"},
      {"[contact]\nk_n = 0", "contact.k_n: expected a float > 0"},
      {"[contact]\nrestitution = 0", "contact.restitution: expected a float in (0, 1]"},
      {"[contact]\nfriction = -0.1", "contact.friction: expected a float >= 0"},
      {"[run]\nangle_deg = 90", "run.angle_deg: expected a float in [0, 90)"},
      {"[run]\ndt = 0", "run.dt: expected a float > 0"},
      {"[run]\nduration = -1", "run.duration: expected a float >= 0"},
      {"[run]\ncheckpoint_every = -2", "run.checkpoint_every: expected a float >= 0"},
      {"[output]\nprofile_every = -1", "output.profile_every: expected a float >= 0"},
      {"[output]\nsnapshot_format = \"png\"",
       "output.snapshot_format: expected one of \"dump\", \"xyz\", got string \"png\""},
      {"[run]\ndt = inf", "run.dt: expected a float > 0, got float inf"},
      {"[run]\nduration = nan", "run.duration: expected a float >= 0"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    const std::string e = error_of(c.text);
    CHECK_THAT(e, Contains("m.toml:2:1: ") && Contains(c.message));
  }
}

TEST_CASE("the contact.* keys take the engine's ranges, stated once in core", "[manifest]") {
  for (const chute::core::ContactParamRule& rule : chute::core::kContactParamRules) {
    const std::string key = "contact." + std::string(rule.name);
    INFO(key);
    const KeyInfo* info = find_key(key);
    REQUIRE(info != nullptr);
    CHECK(info->expected == rule.expected);
    // A manifest accepts a value exactly where the engine's validate() does.
    // (values a stable time step allows: the manifest checks dt against the collision too)
    for (double v : {-1.0, 0.0, 0.5, 1.0, 1.5}) {
      INFO(v);
      char text[96];
      std::snprintf(text, sizeof text, "[contact]\n%s = %.17g\n", std::string(rule.name).c_str(), v);
      bool parsed = true;
      try {
        const Manifest m = parse_manifest(text, "m.toml");
        chute::core::ContactParams c;
        c.*rule.field = v;
        CHECK(c.validate().empty());
        CHECK(m.contact.*rule.field == v);
      } catch (const ManifestError& e) {
        parsed = false;
        CHECK_THAT(std::string(e.what()), Contains(key + ": expected " + std::string(rule.expected)));
      }
      CHECK(parsed == rule.allowed(v));
    }
  }
}

TEST_CASE("every key-level problem is reported at once", "[manifest]") {
  const std::string e = error_of("[run]\ndt = -1\nduration = \"x\"\n[output]\nbogus = 1\n");
  CHECK_THAT(e, Contains("run.dt") && Contains("run.duration") && Contains("output.bogus"));
}

TEST_CASE("a TOML syntax error reports file:line:col", "[manifest]") {
  const std::string e = error_of("[run]\ndt = = 1\n");
  CHECK_THAT(e, Contains("m.toml:2:") && Contains("TOML syntax error"));
  CHECK_THAT(error_of("[run]\ndt = 1\n[run]\n"), Contains("m.toml:3:"));
}

TEST_CASE("the box must span twice the largest interaction range", "[manifest]") {
  // alpha 2, spread 0.1: r_max = 1.1, so the side must be >= 2 * (2.2 + 0.5) = 5.4.
  Manifest m;
  CHECK(minimum_box_side(m) == Approx(5.4));
  CHECK_NOTHROW(parse_manifest("[geometry]\nlength = 5.4\nwidth = 5.4\n", "ok.toml"));
  CHECK_THAT(error_of("[geometry]\nlength = 5.3\n"),
             Contains("m.toml: geometry.length = 5.3 is smaller than twice") && Contains("5.4"));
  CHECK_THAT(error_of("[geometry]\nwidth = 5\n"), Contains("geometry.width = 5"));
  // A larger alpha needs a larger box even when the geometry keys are untouched.
  CHECK_THAT(error_of("[particles]\nalpha = 8\n"), Contains("geometry.width = 10"));
}

TEST_CASE("a time step above t_c/50 is refused with the limit stated", "[manifest]") {
  const Manifest d;
  const StabilityLimit lim = stability_limit(d);
  // The same collision time by hand: two fines of radius 0.45, m_eff = m/2.
  const double r = 0.45, mass = 4.0 / 3.0 * std::numbers::pi * r * r * r, meff = mass / 2;
  const double l = std::log(0.9),
               beta = -2 * l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  const double h = beta * std::sqrt(2e5 * meff) / (2 * meff);
  CHECK(lim.collision_time == Approx(std::numbers::pi / std::sqrt(2e5 / meff - h * h)));
  CHECK(lim.dt_max == Approx(lim.collision_time / 50));

  CHECK(error_of("[run]\ndt = 1e-3\n") ==
        "m.toml: run.dt = 0.001 exceeds the stability limit t_c/50 = 6.14e-05 "
        "(t_c = 3.07e-03, smallest fine-fine collision)");
  // Softer contacts raise the limit: the demo's dt is fine with its k_n.
  CHECK_NOTHROW(parse_manifest("[contact]\nk_n = 2e4\n[run]\ndt = 1.5e-4\n", "soft.toml"));
  // A wider size spread makes the smallest fine lighter and the limit tighter.
  CHECK_THAT(error_of("[particles]\nsize_spread = 0.45\n"), Contains("run.dt = 5e-05 exceeds"));
}

TEST_CASE("a manifest built in code is validated like one read from a file", "[manifest]") {
  Manifest m;
  m.contact.restitution = 1.5;  // built in code, bypassing the reader
  try {
    validate_manifest(m, "code");
    FAIL("accepted restitution 1.5");
  } catch (const ManifestError& e) {
    CHECK_THAT(std::string(e.what()), Contains("code: contact.restitution"));
  }
  m = Manifest{};
  m.run.dt = 1.0;
  CHECK_THROWS_WITH(validate_manifest(m, "code"), Contains("code: run.dt = 1 exceeds"));
  CHECK_NOTHROW(validate_manifest(Manifest{}, "code"));
}

TEST_CASE("load_manifest names the file in its messages", "[manifest]") {
  const auto dir = std::filesystem::temp_directory_path() / "chute_test_manifest";
  std::filesystem::create_directories(dir);
  const auto file = dir / "bad.toml";
  std::ofstream(file) << "[run]\n\ndt = \"abc\"\n";
  try {
    load_manifest(file);
    FAIL("accepted a string dt");
  } catch (const ManifestError& e) {
    CHECK_THAT(std::string(e.what()), Contains(file.string() + ":3:1: run.dt"));
  }
  const auto good = dir / "good.toml";
  std::ofstream(good) << "[particles]\nseed = 42\n";
  CHECK(load_manifest(good).particles.seed == 42);
  CHECK_THROWS_AS(load_manifest(dir / "missing.toml"), ManifestError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("overrides given with --set are read and validated like a manifest", "[manifest]") {
  const Manifest base = parse_manifest("preset = \"tiny\"\n", "base.toml");

  const Manifest m =
      with_overrides(base, {"run.angle_deg=24", "particles.seed = 7", "output.snapshot_format=xyz",
                            "output.snapshot_compress=true", "run.dt=1e-4"});
  CHECK(m.run.angle_deg == 24.0);
  CHECK(m.particles.seed == 7);
  CHECK(m.output.snapshot_format == "xyz");
  CHECK(m.output.snapshot_compress);
  CHECK(m.run.dt == 1e-4);
  CHECK(with_overrides(base, {"output.snapshot_format=\"dump\""}).output.snapshot_format == "dump");
  CHECK(base.run.angle_deg == 22.0);  // the input is untouched

  auto error_for = [&](const std::string& a) -> std::string {
    try {
      with_overrides(base, {a});
    } catch (const ManifestError& e) {
      return e.what();
    }
    FAIL("accepted --set " << a);
    return {};
  };
  CHECK_THAT(error_for("run.dtt=1"), Contains("unknown key run.dtt"));
  CHECK_THAT(error_for("run.dt"), Contains("expected section.key=value"));
  CHECK_THAT(error_for("run.dt=abc"), Contains("run.dt: expected a float > 0"));
  CHECK_THAT(error_for("run.dt=-1"), Contains("run.dt: expected a float > 0, got float -1"));
  CHECK_THAT(error_for("output.snapshot_format=png"), Contains("got string \"png\""));
  CHECK_THAT(error_for("particles.seed=1.5"), Contains("particles.seed"));
  CHECK_THAT(error_for("preset=demo"), Contains("preset cannot be set"));
  CHECK_THAT(error_for("run.dt=1\nrun.angle_deg = 3"), Contains("run.dt"));
  // Cross-key rules run after all assignments.
  CHECK_THAT(error_for("run.dt=1e-2"), Contains("exceeds the stability limit"));
  CHECK_NOTHROW(
      with_overrides(base, {"particles.alpha=4", "geometry.length=12", "geometry.width=12"}));
  CHECK_THAT(error_for("particles.alpha=4"), Contains("geometry.length = 8 is smaller"));
}

TEST_CASE("describe writes TOML that reads back to the same manifest", "[manifest]") {
  Manifest m = parse_manifest(
      "preset = \"paper\"\n[particles]\nalpha = 6\nseed = 99\n"
      "[output]\nsnapshot_format = \"xyz\"\n",
      "paper6.toml");
  const std::string text = describe(m);
  CHECK_THAT(text, Contains("preset = \"paper\"") && Contains("[geometry]") &&
                       Contains("length = 100.0") && Contains("k_t_ratio = 0.2857142857142857"));
  const Manifest back = parse_manifest(text, "described.toml");
  CHECK(back.preset == "paper");
  CHECK(canonical_text(back, BuildInfo{}) == canonical_text(m, BuildInfo{}));
}

TEST_CASE("the example manifests in experiments/manifests load", "[manifest]") {
  const std::filesystem::path dir =
      std::filesystem::path(CHUTE_SOURCE_DIR) / "experiments" / "manifests";
  for (const char* name : {"demo.toml", "paper_alpha6_fc0.7.toml", "tiny.toml"}) {
    INFO(name);
    CHECK_NOTHROW(load_manifest(dir / name));
  }
  const Manifest p = load_manifest(dir / "paper_alpha6_fc0.7.toml");
  CHECK(p.particles.alpha == 6.0);
  CHECK(p.particles.coarse_mass_fraction == 0.7);
  CHECK(p.geometry.length == 100.0);
}

TEST_CASE("a run that could only fail at its end is refused at load", "[manifest]") {
  // Issue 28: each of these simulated the whole run, then failed or printed f_c = -nan.
  CHECK_THAT(error_of("preset = \"tiny\"\n[output]\nprofile_every = 0.0\n"),
             Contains("m.toml: output.profile_every = 0: a run that flows needs profile samples"));
  CHECK_THAT(error_of("preset = \"tiny\"\n[output]\naverage_window = 1e-300\n"),
             Contains("m.toml: output.average_window = 1e-300: expected 0 (every sample) or at "
                      "least one step"));
  // What stays allowed: no flow at all, a window of every sample, a pile of one sphere.
  CHECK_NOTHROW(parse_manifest("preset = \"tiny\"\n[run]\nduration = 0.0\n[output]\n"
                               "profile_every = 0.0\n", "ok.toml"));
  CHECK_NOTHROW(parse_manifest("preset = \"tiny\"\n[output]\naverage_window = 0.0\n", "ok.toml"));
  CHECK_NOTHROW(parse_manifest("preset = \"tiny\"\n[geometry]\nresting_height = 0.3\n", "ok.toml"));
}
