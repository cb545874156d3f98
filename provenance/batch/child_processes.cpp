#include "provenance/batch/child_processes.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "provenance/batch/spawn.hpp"

namespace chute::provenance {
namespace {

// The child writes stdout and stderr to its log and dies with this process. -1: it could
// not be started (the program or the log cannot be opened).
pid_t start(const std::filesystem::path& program, const ChildCommand& c) {
  ChildSpec spec;
  spec.argv = c.argv;
  if (spec.argv.empty()) spec.argv.push_back(program.filename().string());
  spec.program = program.string();
  spec.output_file = c.log.string();
  spec.die_with_parent = true;
  const Spawned child = spawn_child(spec);
  if (child.pid < 0) {
    // Said in the log, where a failed command's reason is looked for (tail_of_file).
    std::ofstream(c.log, std::ios::app)
        << "cannot start " << spec.program << ": " << std::strerror(child.error) << "\n";
  }
  return child.pid;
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
      const pid_t child = start(program, commands[next]);
      if (started) started(next);
      if (child < 0) {
        codes[next] = 127;
        if (finished) finished(next, 127);
      } else {
        running.emplace(child, next);
      }
      ++next;
    }
    if (running.empty()) continue;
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
