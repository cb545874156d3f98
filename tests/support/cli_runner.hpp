// Helpers for the end-to-end tests, which drive the real `chute` binary: run a command with
// a deadline (and SIGKILL it when the deadline passes, which doubles as "kill -9 after a
// delay"), capture its output, and snapshot directory trees to prove a command left a
// store exactly as it found it. Scratch directories are storage_fixtures.hpp's ScratchDir.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "storage_fixtures.hpp"

extern char** environ;

namespace chute::test {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code = -1;    // the exit status, or -1 if a signal ended the process
  int signal = 0;        // the signal that ended it, if any
  bool killed = false;   // we sent SIGKILL because the deadline passed
  std::string out, err;  // everything it wrote to stdout / stderr
  double seconds = 0.0;  // wall time from spawn to exit

  // The last non-empty line of stdout (where `chute run` prints its digest).
  std::string last_out_line() const {
    std::istringstream in(out);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return last;
  }
  // For assertion messages: enough to see what went wrong without a debugger.
  std::string describe() const {
    std::ostringstream s;
    s << "exit " << exit_code << " signal " << signal << (killed ? " (killed)" : "") << " after "
      << seconds << " s\n--- stdout ---\n"
      << out << "--- stderr ---\n"
      << err;
    return s.str();
  }
};

namespace detail {

inline void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Reads what is available on fd into sink; closes fd at end of file.
inline void drain(int& fd, std::string& sink) {
  char buffer[65536];
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  if (n > 0) {
    sink.append(buffer, static_cast<std::size_t>(n));
  } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
    close_fd(fd);
  }
}

}  // namespace detail

// Runs argv[0] (a path, not searched in PATH) with argv, inheriting the environment, with
// stdin from /dev/null. If it has not exited `deadline` after the start it is sent SIGKILL
// (result.killed); so it is as soon as `kill_when`, if given, returns true: it is called
// every couple of milliseconds with the output so far, to kill at a moment the test
// recognises (a line on stderr, a file appearing) rather than at a guessed time. With
// stderr_tty its stderr is a pseudo-terminal instead of a pipe, as when a person watches it
// (`chute` draws its progress differently there). posix_spawn rather than fork: the test
// process may have OpenMP threads.
using KillCondition = std::function<bool(const CommandResult& so_far)>;
inline CommandResult run_command(const std::vector<std::string>& argv,
                                 std::chrono::milliseconds deadline, bool stderr_tty = false,
                                 const KillCondition& kill_when = {}) {
  if (argv.empty()) throw std::invalid_argument("run_command: empty argv");
  auto fail = [](const std::string& what) {
    throw std::runtime_error(what + ": " + std::strerror(errno));
  };
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) fail("pipe");
  // err_pipe[0] is what we read stderr from, err_pipe[1] what the child writes to.
  if (!stderr_tty) {
    if (::pipe2(err_pipe, O_CLOEXEC) != 0) fail("pipe");
  } else {
    err_pipe[0] = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (err_pipe[0] < 0 || ::grantpt(err_pipe[0]) != 0 || ::unlockpt(err_pipe[0]) != 0)
      fail("posix_openpt");
    // We hold the terminal side open ourselves until the child has exited: a pty master
    // reads as hung up whenever no one has it open, even before the child opened it.
    err_pipe[1] = ::open(::ptsname(err_pipe[0]), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (err_pipe[1] < 0) fail("open pty");
  }

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  const auto start = std::chrono::steady_clock::now();
  pid_t pid = -1;
  const int spawn_error = ::posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  if (!stderr_tty) detail::close_fd(err_pipe[1]);
  if (spawn_error != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    detail::close_fd(err_pipe[1]);
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(spawn_error));
  }

  CommandResult r;
  int fds[2] = {out_pipe[0], err_pipe[0]};
  std::string* sinks[2] = {&r.out, &r.err};
  const auto kill_at = start + deadline;
  // Until stdout ends (the child exited) and, for a pipe, stderr too; a pty's end is read
  // after the child is reaped.
  while (fds[0] >= 0 || (fds[1] >= 0 && !stderr_tty)) {
    int wait_ms = -1;
    if (!r.killed) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          kill_at - std::chrono::steady_clock::now());
      if (left.count() <= 0 || (kill_when && kill_when(r))) {
        ::kill(pid, SIGKILL);
        r.killed = true;
      } else {
        wait_ms = static_cast<int>(left.count()) + 1;
        if (kill_when) wait_ms = std::min(wait_ms, 2);
      }
    }
    pollfd p[2];
    nfds_t n = 0;
    int which[2];
    for (int k = 0; k < 2; ++k) {
      if (fds[k] < 0) continue;
      p[n] = {fds[k], POLLIN, 0};
      which[n++] = k;
    }
    const int ready = ::poll(p, n, wait_ms);
    if (ready < 0 && errno != EINTR) fail("poll");
    for (nfds_t i = 0; ready > 0 && i < n; ++i)
      if (p[i].revents != 0) detail::drain(fds[which[i]], *sinks[which[i]]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (stderr_tty) {
    // With the last terminal-side descriptor closed, the master reads what is buffered,
    // then fails with EIO.
    detail::close_fd(err_pipe[1]);
    while (fds[1] >= 0) detail::drain(fds[1], r.err);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  // A process that exited on its own just before the kill landed is not "killed".
  if (r.killed && r.signal != SIGKILL) r.killed = false;
  return r;
}

// The files of a directory tree: relative path -> "dir" or "file <mode> <bytes>", so two
// snapshots are equal iff names, kinds, permissions and contents all are. nullopt if root
// does not exist (a command that must not write may not create it either). Paths for which
// `contents_ignored` is true are recorded by name and kind only.
using TreeSnapshot = std::map<std::string, std::string>;
inline std::optional<TreeSnapshot> snapshot_directory(
    const fs::path& root, const std::function<bool(const std::string&)>& contents_ignored = {}) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return std::nullopt;
  TreeSnapshot tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string rel = fs::relative(entry.path(), root).string();
    if (entry.is_directory()) {
      tree[rel] = "dir";
      continue;
    }
    if (contents_ignored && contents_ignored(rel)) {
      tree[rel] = "file";
      continue;
    }
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    tree[rel] = "file " + std::to_string(static_cast<unsigned>(entry.status().permissions())) +
                " " + bytes.str();
  }
  return tree;
}

}  // namespace chute::test
