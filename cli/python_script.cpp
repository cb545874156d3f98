#include "cli/python_script.hpp"

#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "provenance/batch/spawn.hpp"

namespace chute::cli {

using provenance::ChildSpec;
using provenance::spawn_child;
using provenance::Spawned;

int run_python_script(const std::string& verb, const std::string& script,
                      const std::vector<std::string>& args) {
  const auto path = std::filesystem::read_symlink("/proc/self/exe").parent_path() / script;
  if (!std::filesystem::exists(path))
    throw std::runtime_error(verb + ": script not found: " + path.string());
  // The script runs under a small bootstrap that turns what the system does to a figure
  // script into one chute line: a reader that stops early (`chute diff A B | head -1`) ends
  // it quietly, and an OSError (an -o path that is a file, a full disk) is reported as
  // "VERB: error: ..." with exit 1, never as a Python traceback (issue 28).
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
  ChildSpec spec;
  spec.argv = {"python3", "-c", kBootstrap, verb, file};
  spec.argv.insert(spec.argv.end(), args.begin(), args.end());
  spec.program = interpreter;
  const Spawned child = spawn_child(spec);
  if (child.pid < 0) {
    std::fprintf(stderr, "%s: cannot start %s: %s\n", verb.c_str(), interpreter.c_str(),
                 std::strerror(child.error));
    return 127;
  }
  const pid_t pid = child.pid;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(verb + ": lost track of python3");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace chute::cli
