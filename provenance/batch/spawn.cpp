#include "provenance/batch/spawn.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace chute::provenance {
namespace {

// Everything the child does, async-signal-safe only: it reports a failure as its errno
// on `report` (close-on-exec, so a successful exec closes it unwritten).
[[noreturn]] void become_child(const char* program, char* const argv[], const ChildSpec& s,
                               const char* output_file, pid_t parent, int report) {
  auto fail = [report]() {
    const int e = errno;
    [[maybe_unused]] ssize_t n = ::write(report, &e, sizeof e);
    ::_exit(127);
  };
  if (s.die_with_parent) {
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0) fail();
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
  }
  if (s.stdin_null) {
    const int fd = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || ::dup2(fd, STDIN_FILENO) < 0) fail();
    if (fd != STDIN_FILENO) ::close(fd);
  }
  if (output_file != nullptr) {
    const int fd = ::open(output_file, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0 || ::dup2(fd, STDERR_FILENO) < 0) fail();
  }
  if (s.stdout_fd >= 0 && ::dup2(s.stdout_fd, STDOUT_FILENO) < 0) fail();
  if (s.stderr_fd >= 0 && ::dup2(s.stderr_fd, STDERR_FILENO) < 0) fail();
  ::execv(program, argv);
  fail();
}

}  // namespace

std::string find_in_path(const std::string& program) {
  if (program.find('/') != std::string::npos) return program;
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    // An empty entry is the current directory.
    const std::filesystem::path candidate =
        (dir.empty() ? std::filesystem::path(".") : std::filesystem::path(dir)) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

Spawned spawn_child(const ChildSpec& s) {
  if (s.argv.empty()) return {-1, EINVAL};
  std::string program = s.program.empty() ? s.argv[0] : s.program;
  if (s.search_path) {
    program = find_in_path(program);
    if (program.empty()) return {-1, ENOENT};
  }
  std::vector<std::string> args = s.argv;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) return {-1, errno};
  // Unflushed output would reach the terminal after the child's, or twice.
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    return {-1, e};
  }
  if (pid == 0) {
    become_child(program.c_str(), argv.data(), s,
                 s.output_file.empty() ? nullptr : s.output_file.c_str(), parent, report[1]);
  }
  ::close(report[1]);
  int error = 0;
  ssize_t n;
  while ((n = ::read(report[0], &error, sizeof error)) < 0 && errno == EINTR) {
  }
  ::close(report[0]);
  if (n <= 0) return {pid, 0};  // the exec closed the pipe: the program runs
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return {-1, error != 0 ? error : ECHILD};
}

}  // namespace chute::provenance
