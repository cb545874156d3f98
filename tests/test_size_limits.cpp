// A manifest is sized before anything is allocated (provenance/manifest/size_limits.hpp) and the
// values that cannot make a run (a step count past 2^53, a bin wider than the grid, a time
// step above the tangential or damping limit) are refused with the key. Before, these ended
// in bad_alloc, a silent spin, a settle that never ended or NaN reported as success.
#include <catch2/catch.hpp>

#include <string>

#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/size_limits.hpp"

using namespace chute;
using namespace chute::provenance;
using Catch::Matchers::Contains;

namespace {

std::string error_of(const std::string& toml) {
  try {
    parse_manifest(toml, "m.toml");
  } catch (const ManifestError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("a pile too large to allocate is refused with the estimate and the key",
          "[manifest][size_limits][hardening]") {
  CHECK_THAT(error_of("[geometry]\nlength = 1e300\n"),
             Contains("m.toml: the pile would hold about") && Contains("max_particles"));
  CHECK_THAT(error_of("[geometry]\nresting_height = 1e9\n"), Contains("particles"));
  CHECK_THAT(error_of("[geometry]\nlength = 1e6\nwidth = 1e6\n"), Contains("[limits]"));
  CHECK_THAT(error_of("[geometry]\nlength = inf\n"), Contains("m.toml"));
}

TEST_CASE("a run's disk use is estimated and bounded, and a pile of nothing is refused",
          "[manifest][size_limits][hardening]") {
  // Issue 28: checkpoint_every = 1e-12 checkpoints every step, snapshot_every = 1e-300
  // snapshots every step. On the demo pile (~1300 particles) over 350 tau that is 2.3e6
  // checkpoints: ~700 GiB.
  CHECK_THAT(error_of("preset = \"demo\"\n[run]\ncheckpoint_every = 1e-12\n"),
             Contains("m.toml: the run would write about") && Contains("run.checkpoint_every") &&
                 Contains("max_disk_gib"));
  CHECK_THAT(error_of("preset = \"demo\"\n[output]\nsnapshot_every = 1e-300\n"),
             Contains("output.snapshot_every") && Contains("max_disk_gib"));
  // A user who means it raises the limit; the presets are far below it.
  CHECK(error_of("preset = \"demo\"\n[run]\ncheckpoint_every = 1e-12\n[limits]\n"
                 "max_disk_gib = 1e4\n") == "(accepted)");
  for (const char* preset : {"demo", "tiny", "paper"}) {
    const Manifest m = parse_manifest("preset = \"" + std::string(preset) + "\"\n", "m.toml");
    INFO(preset);
    CHECK(estimate_size(m).disk_bytes < 0.5 * m.limits.max_disk_gib * 1073741824.0);
  }
  CHECK_THAT(error_of("preset = \"tiny\"\n[geometry]\nresting_height = 1e-300\n"),
             Contains("m.toml: geometry.resting_height = 1e-300 builds a pile of no mobile"));
}

TEST_CASE("a step count past what a run can count is refused",
          "[manifest][size_limits][hardening]") {
  CHECK_THAT(error_of("[run]\ndt = 5e-324\n"), Contains("run.dt") && Contains("steps"));
  CHECK_THAT(error_of("[run]\ndt = 1e-9\nduration = 1e6\n"), Contains("max_steps"));
}

TEST_CASE("profile bins must fit the grid and memory", "[manifest][size_limits][hardening]") {
  CHECK_THAT(error_of("[output]\nbin_width = 1e-300\n"), Contains("output.bin_width"));
  CHECK_THAT(error_of("[output]\nbin_width = 1e308\n"),
             Contains("output.bin_width") && Contains("grid's height"));
  CHECK_THAT(error_of("[output]\nvariance_bin_width = 1e308\n"),
             Contains("output.variance_bin_width"));
}

TEST_CASE("the time step limit covers the tangential spring and both dashpots",
          "[manifest][size_limits][hardening]") {
  CHECK_THAT(error_of("[contact]\nk_t_ratio = 1e308\n"),
             Contains("run.dt") && Contains("tangential spring"));
  CHECK_THAT(error_of("[contact]\ntangential_damping = 1e308\n"),
             Contains("run.dt") && Contains("tangential dashpot"));
  // The defaults are bound by the normal collision, as before.
  const Manifest d;
  CHECK(stability_limit(d).shortest_by == "normal collision");
  CHECK(stability_limit(d).dt_max == stability_limit(d).collision_time / 50.0);
}

TEST_CASE("[limits] lets a user who means a big run have it, without changing its id",
          "[manifest][size_limits][hardening]") {
  const std::string big = "[geometry]\nlength = 2000.0\nwidth = 2000.0\n";
  CHECK_THAT(error_of(big), Contains("max_particles"));
  const Manifest m = parse_manifest(
      big + "[limits]\nmax_particles = 1000000000\nmax_memory_gib = 10000.0\n", "big.toml");
  CHECK(m.limits.max_particles == 1000000000u);
  CHECK(estimate_size(m).particles > 1.0e7);
  // The limits are not part of the canonical manifest: same values, same run id.
  const Manifest plain = parse_manifest("preset = \"tiny\"\n", "a.toml");
  const Manifest limited =
      parse_manifest("preset = \"tiny\"\n[limits]\nmax_steps = 5000000\n", "b.toml");
  CHECK(canonical_text(plain, build_info()) == canonical_text(limited, build_info()));
  CHECK_THAT(error_of("[limits]\nmax_particles = 0\n"), Contains("limits.max_particles"));
  CHECK_THAT(error_of("[limits]\nmax_cores = 3\n"), Contains("unknown key limits.max_cores"));
  // A float for an integer limit (fuzz_manifest's first finding: it threw bad_variant_access).
  CHECK_THAT(error_of("[limits]\nmax_particles = 1e300\n"), Contains("limits.max_particles"));
  CHECK_THAT(error_of("[limits]\nmax_memory_gib = \"big\"\n"), Contains("limits.max_memory_gib"));
}

TEST_CASE("the shipped manifests fit the default limits", "[manifest][size_limits][hardening]") {
  for (const char* name : {"demo.toml", "demo_22deg.toml", "paper_alpha6_fc0.7.toml", "tiny.toml"})
    CHECK_NOTHROW(load_manifest(std::string(CHUTE_SOURCE_DIR) + "/experiments/manifests/" + name));
  CHECK_NOTHROW(parse_manifest("preset = \"paper\"\n[particles]\nalpha = 8.0\n", "paper8"));
}

TEST_CASE("raised limits survive describe(), as a sweep's point manifests need",
          "[manifest][size_limits][hardening]") {
  const Manifest m = parse_manifest(
      "preset = \"tiny\"\n[limits]\nmax_particles = 123456789\nmax_memory_gib = 64.5\n", "m.toml");
  const Manifest back = parse_manifest(describe(m), "described");
  CHECK(back.limits.max_particles == 123456789u);
  CHECK(back.limits.max_memory_gib == 64.5);
  CHECK(back.limits.max_steps == LimitsSection{}.max_steps);
  // Default limits add nothing to the description.
  CHECK(describe(parse_manifest("preset = \"tiny\"\n", "t")).find("[limits]") == std::string::npos);
}
