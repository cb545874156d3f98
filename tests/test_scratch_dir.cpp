// provenance/scratch_dir and child_processes: the helpers of reproduce and sweep.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "provenance/batch/child_processes.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute::provenance;
namespace fs = std::filesystem;

TEST_CASE("a scratch dir is removed by its owner, and an abandoned one by the next owner",
          "[scratch]") {
  chute::test::ScratchDir parent;
  fs::path kept;
  {
    ScratchDir s("unit", parent.path());
    kept = s.path();
    REQUIRE(fs::is_directory(kept));
    REQUIRE(kept.filename().string().starts_with("chute-unit-"));
    // A second owner leaves a live one alone.
    ScratchDir other("unit", parent.path());
    REQUIRE(fs::is_directory(kept));
  }
  REQUIRE_FALSE(fs::exists(kept));

  // What kill -9 leaves: the directory with an owner file nobody holds locked.
  const fs::path abandoned = parent.path() / "chute-unit-abcdef";
  fs::create_directories(abandoned / "store");
  std::ofstream(abandoned / ".owner") << "";
  const fs::path foreign = parent.path() / "chute-unit-noowner";  // no owner file: not ours
  fs::create_directories(foreign);
  const fs::path other_purpose = parent.path() / "chute-other-abcdef";
  fs::create_directories(other_purpose);
  std::ofstream(other_purpose / ".owner") << "";
  { ScratchDir s("unit", parent.path()); }
  REQUIRE_FALSE(fs::exists(abandoned));
  REQUIRE(fs::exists(foreign));
  REQUIRE(fs::exists(other_purpose));
}

TEST_CASE("child processes run at most N at a time and report exit codes and signals",
          "[scratch]") {
  chute::test::ScratchDir dir;
  const fs::path sh = "/bin/sh";
  auto cmd = [&](const std::string& script, const std::string& log) {
    return ChildCommand{{"sh", "-c", script}, dir.path() / log};
  };
  // Each records when it runs; with 2 jobs at most two overlap.
  const std::string slot = (dir.path() / "slot").string();
  const std::string script = "mkdir " + slot + "-$$ && sleep 0.3 && set -- " + slot +
                             "-* && echo $# && rmdir " + slot + "-$$";
  std::vector<ChildCommand> cmds = {
      cmd(script, "a"),   cmd(script, "b"),       cmd(script, "c"),
      cmd("exit 3", "d"), cmd("kill -9 $$", "e"), cmd("echo out; echo err >&2; exit 0", "f")};
  std::size_t started = 0, finished = 0;
  const auto codes = run_children(
      sh, cmds, 2, [&](std::size_t) { ++started; }, [&](std::size_t, int) { ++finished; });
  REQUIRE(codes == std::vector<int>{0, 0, 0, 3, 128 + 9, 0});
  REQUIRE(started == 6);
  REQUIRE(finished == 6);
  for (const char* log : {"a", "b", "c"}) {
    const std::string printed = chute::test::read_file(dir.path() / log);
    INFO("log " << log << ": \"" << printed << "\"");
    REQUIRE(printed.find_first_of("0123456789") != std::string::npos);
    const int overlap = std::stoi(printed);
    REQUIRE(overlap >= 1);
    REQUIRE(overlap <= 2);
  }
  REQUIRE(chute::test::read_file(dir.path() / "f") == "out\nerr\n");
  REQUIRE(tail_of_file(dir.path() / "f", 1) == "err\n");
  REQUIRE(run_children("/nonexistent/program", {cmd("", "g")}, 1) == std::vector<int>{127});
}
