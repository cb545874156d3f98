#include "cli/python_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace chute::cli {

int run_python_script(const std::string& verb, const std::string& script,
                      const std::vector<std::string>& args) {
  const auto path = std::filesystem::read_symlink("/proc/self/exe").parent_path() / script;
  if (!std::filesystem::exists(path))
    throw std::runtime_error(verb + ": script not found: " + path.string());
  // argv built before fork: the child only calls exec.
  const std::string interpreter = "/usr/bin/python3", file = path.string();
  std::vector<char*> argv{const_cast<char*>("python3"), const_cast<char*>(file.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(verb + ": cannot fork to start python3");
  if (pid == 0) {
    execv(interpreter.c_str(), argv.data());
    std::perror((verb + ": cannot start " + interpreter).c_str());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(verb + ": lost track of python3");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace chute::cli
