// Start sources (provenance/run/start_sources.hpp): the settled pile a run starts from is the
// state `chute run` checkpoints at its flow start, and what export-lammps writes.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "core/digest.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/start_sources.hpp"
#include "storage/run_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Contains;

TEST_CASE("the settled pile is the state a run checkpoints at its flow start",
          "[provenance][pile]") {
  const provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  std::vector<std::string> notices;
  std::uint64_t checks = 0, last_step = 0, limit = 0;
  provenance::StartCallbacks callbacks;
  callbacks.notice = [&](const std::string& t) { notices.push_back(t); };
  callbacks.settling = [&](const core::Simulation& sim, std::uint64_t step,
                           std::uint64_t max_steps, double ke) {
    ++checks;
    CHECK(step > last_step);
    CHECK(sim.step_count() == step);
    CHECK(ke >= 0.0);
    last_step = step;
    limit = max_steps;
  };
  const core::Simulation start = provenance::settled_pile(m, callbacks);
  CHECK(checks > 0);
  CHECK(start.step_count() == last_step);
  CHECK(last_step <= limit);
  REQUIRE(notices.size() == 2);
  CHECK_THAT(notices[0], Contains("pile: ") && Contains(" fine, ") && Contains("f_c = "));
  CHECK_THAT(notices[1], Contains("settled after " + std::to_string(last_step) + " steps"));

  test::ScratchDir dir;
  storage::RunStore store(dir.path() / "store");
  provenance::DriverOptions options;
  options.max_flow_steps = 0;  // stop at the flow start
  const provenance::RunResult r = provenance::start_run(store, m, options);
  const storage::RunStatus status = store.status(r.run_id);
  REQUIRE(status.checkpoints.size() == 1);
  CHECK(status.checkpoints.front().step == start.step_count());
  CHECK(status.checkpoints.front().digest == core::to_hex(core::state_digest(start.state())));
}
