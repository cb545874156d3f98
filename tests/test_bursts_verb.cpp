// End-to-end: `chute bursts` prints the catalogue as a table, CSV and JSON and draws it;
// a short flow without a burst says so in each form, and bad thresholds are refused.
#include <catch2/catch.hpp>

#include <string>

#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

TEST_CASE("bursts: the catalogue of a run as a table, CSV, JSON and a figure",
          "[workflows][bursts]") {
  const Parent& p = parent();
  const std::string store = p.store.string();
  REQUIRE_THAT(chute_ok({"bursts", p.id, "--store", store}).out,
               Contains("run " + p.id + ": 0 bursts"));
  const auto csv = chute_ok({"bursts", p.id, "--csv", "--store", store}).out;
  REQUIRE(csv.rfind("burst,start_time,start_step,peak_time", 0) == 0);
  REQUIRE(std::count(csv.begin(), csv.end(), '\n') == 1);  // the header alone
  REQUIRE_THAT(chute_ok({"bursts", p.id, "--json", "--store", store}).out,
               Contains("\"bursts\":[]") && Contains("\"count\":0"));
  ScratchDir dir;
  const fs::path png = dir.path() / "b.png";
  chute_ok({"bursts", p.id, "--plot", "-o", png.string(), "--store", store});
  REQUIRE(fs::file_size(png) > 1000);
  const auto bad = chute_cmd({"bursts", p.id, "--ke-factor", "2", "--release", "3", "--store", store});
  REQUIRE(bad.exit_code == 1);
  REQUIRE_THAT(bad.err, Contains("--release must lie between 1 and --ke-factor"));
  const auto both = chute_cmd({"bursts", p.id, "--csv", "--json", "--store", store});
  REQUIRE(both.exit_code == 1);
}
