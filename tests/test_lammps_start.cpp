// Runs that start from a LAMMPS data file: the particles arrive bit for bit, the file is
// pinned into the run id and kept in the store, and reproduce and bundles carry it.
#include <catch2/catch.hpp>

#include <bit>
#include <fstream>

#include "core/rng.hpp"
#include "core/sha256.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/run/bundle.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/reproduce.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/checkpoint.hpp"
#include "storage/lammps_data.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

bool same(const core::Vec3& a, const core::Vec3& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

// The tiny preset's pile with random velocities and spins, as a LAMMPS data file.
core::State write_start(const fs::path& file) {
  provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  core::State s = experiments::build_pile(provenance::pile_spec(m)).state;
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    if (s.particles.frozen[k]) continue;
    for (std::uint64_t c = 0; c < 3; ++c) {
      s.particles.velocity[k][c] = core::uniform(-0.5, 0.5, 7, k, core::Purpose::test, c);
      s.particles.angular_velocity[k][c] =
          core::uniform(-1.0, 1.0, 7, k, core::Purpose::test, c + 3);
    }
  }
  storage::write_lammps_data(file, s, "test start");
  return s;
}

// A manifest file next to the data file, which it names by a relative path. The unsettled
// pile stands twice as tall as tiny's resting height; the profiles must cover it.
fs::path write_manifest(const fs::path& dir, const std::string& extra = "") {
  const fs::path file = dir / "from_data.toml";
  std::ofstream(file) << "preset = \"tiny\"\n[geometry]\nresting_height = 16.0\n"
                      << "[initial]\nlammps_data = \"start.data\"\n"
                      << extra;
  return file;
}

// The start file and its manifest written in `dir`, and the manifest pinned to the file.
provenance::PinnedStart pinned_start(const fs::path& dir) {
  write_start(dir / "start.data");
  const fs::path manifest_file = write_manifest(dir);
  return provenance::pin_lammps_start(provenance::load_manifest(manifest_file), manifest_file);
}

}  // namespace

TEST_CASE("a run from a LAMMPS data file starts from its particles bit for bit",
          "[provenance][lammps_start]") {
  test::ScratchDir dir;
  const core::State written = write_start(dir.path() / "start.data");
  const fs::path manifest_file = write_manifest(dir.path());
  const auto m = provenance::load_manifest(manifest_file);
  const auto pinned = provenance::pin_lammps_start(m, manifest_file);
  CHECK(pinned.manifest.initial.lammps_data_sha256 == core::sha256_hex(pinned.bytes));

  storage::RunStore store(dir.path() / "store");
  provenance::DriverOptions d;
  d.max_flow_steps = 10;
  const auto r = provenance::start_run(store, pinned.manifest, d, &pinned.bytes);
  CHECK_FALSE(r.finished);

  // The file is an object under its own SHA-256, byte for byte.
  const auto stored = store.objects().get(pinned.manifest.initial.lammps_data_sha256);
  CHECK(std::string(stored.view()) == pinned.bytes);

  // No settling: the first checkpoint is the data file's state at step 0.
  const auto status = store.status(r.run_id);
  REQUIRE_FALSE(status.checkpoints.empty());
  CHECK(status.checkpoints.front().step == 0);
  const core::State first =
      storage::read_checkpoint(store.objects(), status.checkpoints.front().address).state;
  const auto &a = written.particles, &b = first.particles;
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(a.id[k] == b.id[k]);
    CHECK(a.species[k] == b.species[k]);
    CHECK(a.frozen[k] == b.frozen[k]);
    CHECK(std::bit_cast<std::uint64_t>(a.radius[k]) == std::bit_cast<std::uint64_t>(b.radius[k]));
    CHECK(same(a.position[k], b.position[k]));
    CHECK(same(a.velocity[k], b.velocity[k]));
    CHECK(same(a.angular_velocity[k], b.angular_velocity[k]));
  }

  // Resuming takes the rest from the store, not from the file, which may be gone.
  fs::remove(dir.path() / "start.data");
  const auto resumed = provenance::resume_run(store, r.run_id);
  CHECK(resumed.finished);
}

TEST_CASE("the run id follows the data file's bytes, and a pinned digest guards them",
          "[provenance][lammps_start]") {
  test::ScratchDir dir;
  write_start(dir.path() / "start.data");
  const fs::path manifest_file = write_manifest(dir.path());
  const auto m = provenance::load_manifest(manifest_file);
  const auto id = [](const provenance::Manifest& pm) {
    return provenance::run_id(provenance::canonical_text(pm, provenance::build_info()));
  };
  const auto first = provenance::pin_lammps_start(m, manifest_file);

  // The last digit of the first atom's x changed: another file, another run.
  std::string text = first.bytes;
  const auto atoms = text.find("Atoms");
  REQUIRE(atoms != std::string::npos);
  std::size_t line = text.find('\n', text.find('\n', atoms) + 1) + 1;  // after the blank line
  std::size_t field_end = line;
  for (int field = 0; field < 5; ++field) field_end = text.find(' ', field_end + 1);
  char& digit = text[field_end - 1];
  REQUIRE(digit >= '0');
  REQUIRE(digit <= '9');
  digit = digit == '9' ? '8' : static_cast<char>(digit + 1);
  test::overwrite_file(dir.path() / "start.data", text);
  const auto second = provenance::pin_lammps_start(m, manifest_file);
  CHECK(second.manifest.initial.lammps_data_sha256 != first.manifest.initial.lammps_data_sha256);
  CHECK(id(second.manifest) != id(first.manifest));

  // A manifest that pins the first file's digest refuses the changed file by name.
  const fs::path pinned_file = write_manifest(
      dir.path(), "lammps_data_sha256 = \"" + first.manifest.initial.lammps_data_sha256 + "\"\n");
  const auto pm = provenance::load_manifest(pinned_file);
  CHECK_THROWS_WITH(provenance::pin_lammps_start(pm, pinned_file),
                    Contains("start.data") && Contains("initial.lammps_data_sha256"));
}

TEST_CASE("a data-file run without its start in the store is refused, the store untouched",
          "[provenance][lammps_start]") {
  test::ScratchDir dir;
  const auto pinned = pinned_start(dir.path());
  storage::RunStore store(dir.path() / "store");
  const auto before = test::snapshot_tree(dir.path());
  CHECK_THROWS_WITH(
      provenance::start_run(store, pinned.manifest),
      Contains(pinned.manifest.initial.lammps_data_sha256) && Contains("not in the store"));
  CHECK(test::snapshot_tree(dir.path()) == before);
}

TEST_CASE("reproduce and bundles carry a data-file start", "[provenance][lammps_start]") {
  test::ScratchDir dir;
  const auto pinned = pinned_start(dir.path());
  storage::RunStore store(dir.path() / "store");
  const auto r = provenance::start_run(store, pinned.manifest, {}, &pinned.bytes);
  REQUIRE(r.finished);
  fs::remove(dir.path() / "start.data");

  provenance::ReproduceOptions ro;
  ro.scratch_parent = dir.path();
  const auto here = provenance::reproduce_run(store, r.run_id, ro);
  CHECK(here.identical());
  CHECK(here.compared_steps >= 2);

  const fs::path bundle = dir.path() / "run.chute";
  provenance::export_bundle(store, r.run_id, bundle);
  storage::RunStore other(dir.path() / "other");
  provenance::import_bundle(other, bundle);
  CHECK(other.objects().contains(pinned.manifest.initial.lammps_data_sha256));
  const auto there = provenance::reproduce_run(other, r.run_id, ro);
  CHECK(there.identical());
}

TEST_CASE("a data-file pile taller than the profile grid is refused naming the key",
          "[provenance][lammps_start]") {
  test::ScratchDir dir;
  write_start(dir.path() / "start.data");  // about 22 d tall, unsettled
  const fs::path file = dir.path() / "short.toml";
  std::ofstream(file) << "preset = \"tiny\"\n[initial]\nlammps_data = \"start.data\"\n";
  const auto pinned = provenance::pin_lammps_start(provenance::load_manifest(file), file);
  CHECK_THROWS_WITH(provenance::require_profiles_cover(pinned, file),
                    Contains("short.toml") && Contains("geometry.resting_height"));
  const auto tall = pinned_start(dir.path());
  CHECK_NOTHROW(provenance::require_profiles_cover(tall, dir.path() / "from_data.toml"));
}
