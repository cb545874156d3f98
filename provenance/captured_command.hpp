// Running a program and reading what it printed: how Chute talks to Slurm (sbatch, squeue,
// scontrol), whose answers come on stdout.
#pragma once

#include <string>
#include <vector>

namespace chute::provenance {

struct CapturedOutput {
  int status = 127;  // exit code, 128 + signal, or 127 if it could not be started
  std::string out;
  std::string err;
};

// Runs argv[0], searched in PATH, with stdin from /dev/null, and waits for it.
CapturedOutput run_captured(const std::vector<std::string>& argv);

// True if `program` is an executable file in PATH.
bool in_path(const std::string& program);

}  // namespace chute::provenance
