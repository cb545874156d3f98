#include "provenance/batch/captured_command.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "provenance/batch/spawn.hpp"

namespace chute::provenance {
namespace {

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Reads what is available on fd into sink; closes fd at its end (or a pty's EIO).
void drain(int& fd, std::string& sink) {
  char buffer[65536];
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  if (n > 0)
    sink.append(buffer, static_cast<std::size_t>(n));
  else if (n == 0 || (errno != EINTR && errno != EAGAIN))
    close_fd(fd);
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}

// The child's stdout pipe and stderr pipe or pseudo-terminal: [0] read here, [1] the child's.
struct Channels {
  int out[2] = {-1, -1};
  int err[2] = {-1, -1};
  ~Channels() {
    for (int* fd : {&out[0], &out[1], &err[0], &err[1]}) close_fd(*fd);
  }
};

void open_channels(Channels& c, bool stderr_tty) {
  if (::pipe2(c.out, O_CLOEXEC) != 0) fail("pipe");
  if (!stderr_tty) {
    if (::pipe2(c.err, O_CLOEXEC) != 0) fail("pipe");
    return;
  }
  c.err[0] = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (c.err[0] < 0 || ::grantpt(c.err[0]) != 0 || ::unlockpt(c.err[0]) != 0) fail("posix_openpt");
  // The terminal side stays open here until the child has exited: a pty master reads as
  // hung up whenever no one has it open, even before the child opened it.
  c.err[1] = ::open(::ptsname(c.err[0]), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (c.err[1] < 0) fail("open pty");
}

// Starts argv with stdin /dev/null and the channels' child ends; its error number.
int spawn(const std::vector<std::string>& argv, bool search_path, const Channels& c, pid_t& pid) {
  ChildSpec spec;
  spec.argv = argv;
  spec.search_path = search_path;
  spec.stdin_null = true;
  spec.stdout_fd = c.out[1];
  spec.stderr_fd = c.err[1];
  const Spawned child = spawn_child(spec);
  pid = child.pid;
  return child.error;
}

// Reads both outputs until stdout ends (and stderr, for a pipe), killing the child when
// the deadline passes or kill_when says so.
void collect(pid_t pid, Channels& c, const CaptureOptions& o,
             std::chrono::steady_clock::time_point start, CapturedOutput& r) {
  int* fds[2] = {&c.out[0], &c.err[0]};
  std::string* sinks[2] = {&r.out, &r.err};
  while (*fds[0] >= 0 || (*fds[1] >= 0 && !o.stderr_tty)) {
    int wait_ms = -1;
    if (!r.killed && (o.deadline || o.kill_when)) {
      const auto left = o.deadline ? std::chrono::duration_cast<std::chrono::milliseconds>(
                                         start + *o.deadline - std::chrono::steady_clock::now())
                                   : std::chrono::milliseconds(1000);
      if (left.count() <= 0 || (o.kill_when && o.kill_when(r))) {
        ::kill(pid, SIGKILL);
        r.killed = true;
      } else {
        wait_ms = static_cast<int>(left.count()) + 1;
        if (o.kill_when) wait_ms = std::min(wait_ms, 2);
      }
    }
    pollfd p[2];
    int which[2];
    nfds_t n = 0;
    for (int k = 0; k < 2; ++k)
      if (*fds[k] >= 0) {
        p[n] = {*fds[k], POLLIN, 0};
        which[n++] = k;
      }
    const int ready = ::poll(p, n, wait_ms);
    if (ready < 0 && errno != EINTR) fail("poll");
    for (nfds_t i = 0; ready > 0 && i < n; ++i)
      if (p[i].revents != 0) drain(*fds[which[i]], *sinks[which[i]]);
  }
}

}  // namespace

CapturedOutput run_captured(const std::vector<std::string>& argv, const CaptureOptions& o) {
  if (argv.empty()) throw std::invalid_argument("run_captured: no program");
  Channels c;
  open_channels(c, o.stderr_tty);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = -1;
  const int error = spawn(argv, o.search_path, c, pid);
  close_fd(c.out[1]);
  if (!o.stderr_tty) close_fd(c.err[1]);
  CapturedOutput r;
  if (error != 0) {
    r.err = "cannot run " + argv[0] + ": " + std::strerror(error);
    return r;
  }
  r.started = true;
  collect(pid, c, o, start, r);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (o.stderr_tty) {
    // With the last terminal-side descriptor closed, the master reads what is buffered,
    // then fails with EIO.
    close_fd(c.err[1]);
    while (c.err[0] >= 0) drain(c.err[0], r.err);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  // A process that exited on its own just before the kill landed is not "killed".
  if (r.killed && r.signal != SIGKILL) r.killed = false;
  return r;
}

bool in_path(const std::string& program) {
  return !find_in_path(program).empty();
}

}  // namespace chute::provenance
