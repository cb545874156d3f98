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
  // argv built before fork: the child only calls exec. The script runs under a small
  // bootstrap that turns what the system does to a figure script into one chute line: a
  // reader that stops early (`chute diff A B | head -1`) ends it quietly, and an OSError
  // (an -o path that is a file, a full disk) is reported as "VERB: error: ..." with exit 1,
  // never as a Python traceback (issue 28).
  const std::string interpreter = "/usr/bin/python3", file = path.string();
  static const char* const kBootstrap =
      "import os, runpy, sys\n"
      "verb, script = sys.argv[1], sys.argv[2]\n"
      "sys.argv = [script] + sys.argv[3:]\n"
      "try:\n"
      "    runpy.run_path(script, run_name='__main__')\n"
      "except BrokenPipeError:\n"
      "    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())\n"
      "    sys.exit(0)\n"
      "except OSError as e:\n"
      "    where = ': ' + str(e.filename) if e.filename else ''\n"
      "    sys.stderr.write(verb + ': error: ' + (e.strerror or str(e)) + where + '\\n')\n"
      "    sys.exit(1)\n";
  std::vector<char*> argv{const_cast<char*>("python3"), const_cast<char*>("-c"),
                          const_cast<char*>(kBootstrap), const_cast<char*>(verb.c_str()),
                          const_cast<char*>(file.c_str())};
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
