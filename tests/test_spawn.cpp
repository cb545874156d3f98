// The one spawner (provenance/batch/spawn): what the child gets as stdin, stdout and
// stderr, and how a program that cannot be started is told apart from one that exits 127.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "provenance/batch/spawn.hpp"

using namespace chute::provenance;
namespace fs = std::filesystem;

namespace {

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("chute-spawn-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST_CASE("a spawned child writes stdout and stderr to its output file, reads /dev/null and "
          "exits with its own status",
          "[spawn]") {
  TempDir dir;
  ChildSpec spec;
  spec.argv = {"sh", "-c", "echo out; echo err >&2; cat; exit 3"};
  spec.program = "/bin/sh";
  spec.stdin_null = true;
  spec.output_file = (dir.path / "log").string();
  const Spawned child = spawn_child(spec);
  REQUIRE(child.pid > 0);
  CHECK(child.error == 0);
  CHECK(wait_for(child.pid) == 3);
  CHECK(read_file(dir.path / "log") == "out\nerr\n");  // `cat` read an empty stdin
}

TEST_CASE("a spawned child's stdout and stderr can be descriptors of the caller", "[spawn]") {
  int out[2], err[2];
  REQUIRE(::pipe(out) == 0);
  REQUIRE(::pipe(err) == 0);
  ChildSpec spec;
  spec.argv = {"sh", "-c", "printf A; printf B >&2"};
  spec.search_path = true;  // "sh" found in PATH
  spec.stdout_fd = out[1];
  spec.stderr_fd = err[1];
  const Spawned child = spawn_child(spec);
  ::close(out[1]);
  ::close(err[1]);
  REQUIRE(child.pid > 0);
  CHECK(wait_for(child.pid) == 0);
  char a = 0, b = 0;
  CHECK(::read(out[0], &a, 1) == 1);
  CHECK(::read(err[0], &b, 1) == 1);
  CHECK(a == 'A');
  CHECK(b == 'B');
  ::close(out[0]);
  ::close(err[0]);
}

TEST_CASE("a program that cannot be started is an error, not a child that exited 127",
          "[spawn]") {
  TempDir dir;
  ChildSpec missing;
  missing.argv = {"no-such-program"};
  missing.program = (dir.path / "no-such-program").string();
  const Spawned a = spawn_child(missing);
  CHECK(a.pid == -1);
  CHECK(a.error == ENOENT);

  ChildSpec not_in_path;
  not_in_path.argv = {"chute-no-such-program-in-path"};
  not_in_path.search_path = true;
  CHECK(spawn_child(not_in_path).error == ENOENT);
  CHECK(find_in_path("chute-no-such-program-in-path").empty());
  CHECK(find_in_path("sh").find("/sh") != std::string::npos);

  // A file that is not executable
  const fs::path text = dir.path / "notes.txt";
  std::ofstream(text) << "not a program\n";
  ChildSpec not_executable;
  not_executable.argv = {"notes.txt"};
  not_executable.program = text.string();
  CHECK(spawn_child(not_executable).error == EACCES);

  // An output file in a folder that does not exist: the child could not be set up
  ChildSpec bad_log;
  bad_log.argv = {"true"};
  bad_log.program = "/bin/true";
  bad_log.output_file = (dir.path / "missing" / "log").string();
  CHECK(spawn_child(bad_log).error == ENOENT);

  // whereas a program that runs and exits 127 is a started child
  ChildSpec exits_127;
  exits_127.argv = {"sh", "-c", "exit 127"};
  exits_127.program = "/bin/sh";
  const Spawned c = spawn_child(exits_127);
  REQUIRE(c.pid > 0);
  CHECK(wait_for(c.pid) == 127);
}
