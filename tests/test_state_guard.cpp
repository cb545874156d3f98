// The run driver's finite-state guard (provenance/run/state_guard.hpp): a run whose state turns
// non-finite or explodes ends with a failed record naming the step and the particle, and no
// checkpoint of that state. Before, such runs ended "finished" with rc 0 and a digest.
// The manifests here are built in code, past the validation that would refuse them, to
// reach the guard itself.
#include <catch2/catch.hpp>

#include "core/sha256.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/state_guard.hpp"
#include "storage/lammps_data.hpp"
#include "storage/run_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;

namespace {

// The events of the one run in `store`.
storage::RunStatus only_run(const storage::RunStore& store) {
  const auto ids = store.list_runs();
  REQUIRE(ids.size() == 1);
  return store.status(ids.front());
}

}  // namespace

TEST_CASE("a start with an exploding particle fails before its first checkpoint",
          "[provenance][state_guard][hardening]") {
  test::ScratchDir dir;
  provenance::Manifest m =
      provenance::parse_manifest("preset = \"tiny\"\n[geometry]\nresting_height = 16.0\n", "tiny");
  core::State s = experiments::build_pile(provenance::pile_spec(m)).state;
  std::size_t k = 0;
  while (s.particles.frozen[k]) ++k;
  s.particles.velocity[k].x() = 1e300;
  const std::string bytes = storage::lammps_data_text(s, "exploding start");
  m.initial.lammps_data = "start.data";
  m.initial.lammps_data_sha256 = core::sha256_hex(bytes);

  storage::RunStore store(dir.path() / "store");
  CHECK_THROWS_AS(provenance::start_run(store, m, {}, &bytes), provenance::UnsoundStateError);
  const storage::RunStatus status = only_run(store);
  REQUIRE(status.failure);
  CHECK_THAT(status.failure->reason, Contains("particle " + std::to_string(s.particles.id[k])) &&
                                         Contains("radii per step"));
  CHECK(status.checkpoints.empty());
  CHECK_FALSE(status.finished);
}

// On its way to NaN the engine bins NaN coordinates at a neighbour rebuild before the
// guard sees the state: core/neighbor_list.cpp clamps them into a border cell (UBSan in
// .ci/sanitize.sh checks there is no NaN-to-int conversion left).
TEST_CASE("a run whose numbers turn to NaN stops with a failed record",
          "[provenance][state_guard][hardening]") {
  test::ScratchDir dir;
  provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  m.contact.k_t_ratio = 1e308;  // validation refuses this dt; the engine alone does not
  storage::RunStore store(dir.path() / "store");
  CHECK_THROWS_WITH(provenance::start_run(store, m, {}), Contains("unsound state at step"));
  const storage::RunStatus status = only_run(store);
  REQUIRE(status.failure);
  CHECK_THAT(status.failure->reason, Contains("particle"));
  CHECK(status.failure->step > 0);
  // Every checkpoint it did write precedes the failure and is of a sound state.
  for (const auto& c : status.checkpoints) CHECK(c.step < status.failure->step);
  CHECK_FALSE(status.finished);
}
