// `chute plot` and the plot of `chute diff`: the figures a user looks at are written, are
// PNG images, and their paths are printed. Drawn by the Python scripts next to the binary.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

test::CommandResult run_chute(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, 300s);
}

// A file that starts with the PNG signature and holds more than a blank canvas would.
bool is_png(const fs::path& file) {
  const std::string bytes = test::read_file(file);
  return bytes.size() > 10000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

}  // namespace

TEST_CASE("chute plot writes the paper's figures of a run and of a slice, and prints their paths",
          "[e2e][plots]") {
  test::ScratchDir dir;
  const std::string store = (dir.path() / "store").string();
  const std::string manifest =
      (fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "wf_flow.toml").string();
  const auto run = run_chute({"run", manifest, "--store", store});
  INFO(run.describe());
  REQUIRE(run.exit_code == 0);
  std::istringstream first(run.out);
  std::string word, id;
  first >> word >> id;
  REQUIRE(word == "run");

  const auto plot = run_chute({"plot", id.substr(0, 8), "--store", store});
  INFO(plot.describe());
  REQUIRE(plot.exit_code == 0);
  const std::set<std::string> expected = {"phi_c.png",
                                          "phi.png",
                                          "vx.png",
                                          "shear_rate.png",
                                          "velocity_variance.png",
                                          "segregation_index.png",
                                          "kinetic_energy.png",
                                          "spacetime.png",
                                          "rdf.png"};
  std::set<std::string> printed;
  std::istringstream lines(plot.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    CHECK(is_png(line));
    printed.insert(fs::path(line).filename().string());
  }
  CHECK(printed == expected);

  // A replayed slice is drawn the same way, into its own folder; a slice that does not
  // exist is refused with the list of those that do.
  const auto replay = run_chute({"replay", id, "--from", "0.18", "--to", "0.36", "--store", store});
  INFO(replay.describe());
  REQUIRE(replay.exit_code == 0);
  const auto sliced = run_chute({"plot", id, "--slice", "1", "--store", store});
  INFO(sliced.describe());
  REQUIRE(sliced.exit_code == 0);
  std::istringstream slice_lines(sliced.out);
  std::size_t slice_figures = 0;
  for (std::string line; std::getline(slice_lines, line);) {
    if (line.empty()) continue;
    CHECK(is_png(line));
    CHECK(fs::path(line).parent_path().filename().string().rfind("slice-", 0) == 0);
    ++slice_figures;
  }
  CHECK(slice_figures >= 8);  // the rdf figure needs the run's end state, a slice has none
  const auto missing = run_chute({"plot", id, "--slice", "2", "--store", store});
  CHECK(missing.exit_code != 0);
  CHECK_THAT(missing.err, Catch::Contains("no slice 2") && Catch::Contains("1 ("));

  // A diff of the run with itself draws its overlay too.
  const std::string png = (dir.path() / "diff.png").string();
  const auto diff = run_chute({"diff", id, id, "--store", store, "-o", png});
  INFO(diff.describe());
  REQUIRE(diff.exit_code == 0);
  CHECK(is_png(png));
}
