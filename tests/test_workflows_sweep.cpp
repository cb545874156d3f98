// End-to-end workflows: a parameter sweep makes its runs and its figure, and repeated does
// nothing.
#include <catch2/catch.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

TEST_CASE("workflows: a 2 x 2 sweep makes 4 runs and its figure, and a second call does nothing",
          "[workflows]") {
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  const std::vector<std::string> args = {"sweep",   wf_manifest().string(), "--alpha", "1.5,2",
                                         "--fc",    "0.3:0.5:0.2",          "--jobs",  "2",
                                         "--store", store_dir.string()};
  const auto first = chute_ok(args);
  const storage::RunStore store(store_dir);
  const auto ids = store.list_runs();
  REQUIRE(ids.size() == 4);
  for (const auto& id : ids) {
    REQUIRE(store.status(id).finished);
    REQUIRE_THAT(first.out, Contains(id.substr(0, 12)));
  }
  for (const char* row : {"1.5      0.3", "1.5      0.5", "2      0.3", "2      0.5"})
    REQUIRE_THAT(first.out, Contains(row));
  // ... and the figure of the sweep, whose path is the last line.
  const fs::path figure = first.last_out_line();
  REQUIRE(figure.extension() == ".png");
  REQUIRE(figure.parent_path() == store_dir / "plots");
  REQUIRE(test::read_file(figure).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  const auto before = test::snapshot_directory(store_dir);
  const auto second = chute_ok(args);
  REQUIRE(test::snapshot_directory(store_dir) == before);
  std::size_t done = 0;
  for (std::size_t at = second.out.find("done before"); at != std::string::npos;
       at = second.out.find("done before", at + 1))
    ++done;
  REQUIRE(done == 4);

  // A point whose box is too small for its alpha is refused before anything runs.
  const fs::path other = dir.path() / "other";
  const auto refused = chute_cmd({"sweep", wf_manifest().string(), "--alpha", "2,4", "--fc", "0.5",
                                  "--store", other.string()});
  REQUIRE(refused.exit_code != 0);
  REQUIRE_THAT(refused.err, Contains("alpha=4"));
  REQUIRE_THAT(refused.err, Contains("geometry.length"));
  REQUIRE_FALSE(fs::exists(other));
}
