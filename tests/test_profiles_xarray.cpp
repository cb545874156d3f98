// A fresh run's profiles.h5 as a physicist opens it without the source (issue 14): xarray
// with the h5netcdf engine, Debian's python3-xarray and python3-h5netcdf. The checks are
// in tests/check_profiles_xarray.py; this drives a real run, and a fork of it, through
// the CLI and runs them, and shows the steady-state verdict in `chute ls`.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "storage/run_store.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"
#include "support/missing_tool.hpp"

using namespace chute;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

test::CommandResult run_chute(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, 300s);
}

// The run id after `word` at the start of a line ("run <id> ...", "fork <id> ...").
std::string id_after(const std::string& out, const std::string& word) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string w, value;
    l >> w >> value;
    if (w == word && value.size() == 64) return value;
  }
  FAIL("no \"" << word << " <id>\" line in: " << out);
  return {};
}

test::CommandResult check_with_xarray(const fs::path& file, const std::string& parent = {}) {
  std::vector<std::string> args = {
      "/usr/bin/python3", std::string(CHUTE_SOURCE_DIR) + "/tests/check_profiles_xarray.py",
      file.string()};
  if (!parent.empty()) {
    args.push_back("--parent");
    args.push_back(parent);
  }
  return test::run_command(args, 120s);
}

}  // namespace

TEST_CASE("a fresh run's profiles.h5 opens in xarray with coordinates, units and its manifest",
          "[e2e][xarray]") {
  if (std::system("/usr/bin/python3 -c 'import xarray, h5netcdf' > /dev/null 2>&1") != 0)
    CHUTE_MISSING_TOOL("/usr/bin/python3 lacks xarray or h5netcdf (apt install python3-xarray "
                       "python3-h5netcdf)");
  test::ScratchDir dir;
  const fs::path store = dir.path() / "store";
  const std::string manifest =
      (fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "e2e_flow.toml").string();
  const auto run = run_chute({"run", manifest, "--store", store.string()});
  INFO(run.describe());
  REQUIRE(run.exit_code == 0);
  const std::string id = id_after(run.out, "run");
  const storage::RunStore s(store);
  const auto checked = check_with_xarray(s.profiles_path(id));
  INFO(checked.describe());
  CHECK(checked.exit_code == 0);

  // A fork's file names its parent, and its manifest (with the [fork] part) is its id.
  const auto status = s.status(id);
  REQUIRE(status.checkpoints.size() >= 3);
  const auto fork =
      run_chute({"fork", id.substr(0, 12) + "@" + std::to_string(status.checkpoints[1].step),
                 "--set", "contact.friction=0.3", "--store", store.string()});
  INFO(fork.describe());
  REQUIRE(fork.exit_code == 0);
  const std::string child = id_after(fork.out, "fork");
  REQUIRE(s.has_run(child));
  const auto child_checked = check_with_xarray(s.profiles_path(child), id);
  INFO(child_checked.describe());
  CHECK(child_checked.exit_code == 0);

  // `chute ls` gives the summary's steady-state verdict of each finished run.
  const auto ls = run_chute({"ls", "--store", store.string()});
  INFO(ls.describe());
  REQUIRE(ls.exit_code == 0);
  CHECK(ls.out.find("steady") != std::string::npos);
  std::istringstream lines(ls.out);
  std::size_t verdicts = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(id.substr(0, 12), 0) != 0 && line.rfind(child.substr(0, 12), 0) != 0) continue;
    CHECK((line.find(" yes ") != std::string::npos || line.find(" no ") != std::string::npos));
    ++verdicts;
  }
  CHECK(verdicts == 2);
}
