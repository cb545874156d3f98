#include "provenance/batch/child_processes.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

namespace chute::provenance {
namespace {

// Between fork and exec only async-signal-safe calls: no allocation, no stdio.
[[noreturn]] void exec_child(const char* program, char* const argv[], const char* log,
                             pid_t parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
  const int fd = ::open(log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ::_exit(127);
  ::dup2(fd, STDOUT_FILENO);
  ::dup2(fd, STDERR_FILENO);
  ::execv(program, argv);
  static const char msg[] = "cannot execute the program\n";
  [[maybe_unused]] ssize_t n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
  ::_exit(127);
}

pid_t start(const std::filesystem::path& program, const ChildCommand& c) {
  std::vector<std::string> args = c.argv;
  if (args.empty()) args.push_back(program.filename().string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = c.log.string();
  const std::string prog = program.string();
  const pid_t parent = ::getpid();
  std::fflush(nullptr);  // unflushed output would be written twice
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) exec_child(prog.c_str(), argv.data(), log.c_str(), parent);
  return pid;
}

int exit_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

std::vector<int> run_children(const std::filesystem::path& program,
                              const std::vector<ChildCommand>& commands, std::size_t jobs,
                              const std::function<void(std::size_t)>& started,
                              const std::function<void(std::size_t, int)>& finished,
                              const std::function<bool()>& stop) {
  if (jobs == 0) jobs = 1;
  std::vector<int> codes(commands.size(), 127);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  bool stopping = false;
  while ((!stopping && next < commands.size()) || !running.empty()) {
    if (stop && !stopping && stop()) {
      stopping = true;
      for (const auto& [child, index] : running) ::kill(child, SIGTERM);
      for (std::size_t k = next; k < commands.size(); ++k) codes[k] = kNotStarted;
      if (running.empty()) break;
    }
    while (!stopping && next < commands.size() && running.size() < jobs) {
      running.emplace(start(program, commands[next]), next);
      if (started) started(next);
      ++next;
    }
    int status = 0;
    // Without a stop to poll, block until a child ends; with one, look every 0.2 s.
    const pid_t pid = ::waitpid(-1, &status, stop && !stopping ? WNOHANG : 0);
    if (pid == 0) {
      ::usleep(200'000);
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    codes[it->second] = exit_status(status);
    if (finished) finished(it->second, codes[it->second]);
    running.erase(it);
  }
  return codes;
}

std::string tail_of_file(const std::filesystem::path& file, std::size_t lines) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) {
    // A progress display rewrites its line with '\r'; keep what was shown last.
    const auto cr = line.find_last_of('\r', line.size() > 1 ? line.size() - 2 : 0);
    if (cr != std::string::npos && cr + 1 < line.size()) line = line.substr(cr + 1);
    all.push_back(line);
  }
  std::string out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k)
    out += all[k] + "\n";
  return out;
}

}  // namespace chute::provenance
