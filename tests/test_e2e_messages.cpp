// End-to-end: what a person reads when something goes wrong is one chute error line
// (issue 28, items 12 and 17): a manifest quoting a huge value keeps the message short and
// names the key; a reader that stops early, or a figure folder that is a file, gives no
// Python traceback.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

CommandResult bash(const std::string& script) {
  return test::run_command({"/bin/bash", "-c", script}, kDeadline);
}

}  // namespace

TEST_CASE("a 50 MB value in a manifest gives a short error naming the key", "[workflows][messages]") {
  ScratchDir dir;
  for (const auto& [table, name] :
       std::vector<std::pair<std::string, std::string>>{{"", "preset"},
                                                        {"[initial]\n", "layout"},
                                                        {"[initial]\n", "lammps_data"},
                                                        {"[particles]\n", "alpha"}}) {
    INFO(name);
    const fs::path m = dir.path() / "big.toml";
    std::ofstream(m) << table << name << " = \"" << std::string(50u << 20, 'x') << "\"\n";
    const auto r = chute_cmd({"run", m.string(), "--store", (dir.path() / "s").string()});
    REQUIRE(r.exit_code == 1);
    REQUIRE(r.err.size() < 4096);
    REQUIRE_THAT(r.err, Contains("big.toml") && Contains(name));
    REQUIRE_FALSE(fs::exists(dir.path() / "s"));
  }
  // A path or verb of 10^5 characters, the same.
  const auto path = chute_cmd({"run", std::string(100000, 'y')});
  REQUIRE(path.exit_code != 0);
  REQUIRE(path.err.size() < 4096);
  const auto verb = chute_cmd({std::string(100000, 'v')});
  REQUIRE(verb.exit_code != 0);
  REQUIRE(verb.err.size() < 4096);
}

TEST_CASE("a reader that stops early and a figure folder that is a file give no traceback",
          "[workflows][messages]") {
  const Parent& p = parent();
  const std::string bin = "'" + std::string(CHUTE_BINARY) + "'";
  const std::string store = " --store '" + p.store.string() + "'";
  ScratchDir dir;
  const auto head = bash(bin + " diff " + p.id + " " + p.id + store + " -o '" +
                         (dir.path() / "d.png").string() + "' | head -1");
  INFO(head.describe());
  REQUIRE(head.exit_code == 0);
  REQUIRE_THAT(head.err, !Contains("Traceback") && !Contains("BrokenPipeError"));

  const fs::path file = dir.path() / "a-file";
  std::ofstream(file) << "mine";
  const auto plot = chute_cmd({"plot", p.id, "-o", file.string(), "--store", p.store.string()});
  INFO(plot.describe());
  REQUIRE(plot.exit_code == 1);
  REQUIRE_THAT(plot.err, Contains("chute plot: error: File exists: " + file.string()));
  REQUIRE_THAT(plot.err, !Contains("Traceback"));
  REQUIRE(test::read_file(file) == "mine");
}

TEST_CASE("the progress line claims no rate it did not measure", "[workflows][messages]") {
  // Issue 28, item 16: a 10-step run printed "5197505 steps/s 5025.99 M particle-steps/s".
  ScratchDir dir;
  const auto r = chute_ok({"run", wf_manifest().string(), "--steps", "10", "--store",
                           (dir.path() / "s").string()});
  const auto line = r.err.substr(r.err.rfind("flowing"));
  INFO(line);
  REQUIRE_THAT(line, Contains("step 10/10  "));
  // Either no rate ("-": under 50 ms) or one timed over at least 50 ms: at most 10 / 0.05.
  const auto at = line.find("step 10/10  ") + std::string("step 10/10  ").size();
  const std::string rate = line.substr(at, line.find(' ', at) - at);
  if (rate != "-") CHECK(std::stod(rate) <= 200.0);
}

TEST_CASE("a duration between profile samples is said at the start", "[workflows][messages]") {
  // Issue 28, item 13: duration 0.4 with samples every 0.25 ends without a sample at 0.4.
  ScratchDir dir;
  const fs::path m = dir.path() / "odd.toml";
  std::ofstream(m) << "preset = \"tiny\"\n[run]\nduration = 0.4\n[output]\nprofile_every = 0.25\n";
  const auto r = chute_ok({"run", m.string(), "--store", (dir.path() / "s").string()});
  REQUIRE_THAT(r.err, Contains("note: run.duration 0.4 is not a multiple of output.profile_every "
                               "0.25: the last profile sample is at flow time 0.25, not at the end"));
  const fs::path whole = dir.path() / "whole.toml";
  std::ofstream(whole) << "preset = \"tiny\"\n";  // duration 1, samples every 0.25
  const auto even = chute_ok({"run", whole.string(), "--store", (dir.path() / "w").string()});
  REQUIRE_THAT(even.err, !Contains("is not a multiple"));
}
