// Running a program and reading what it printed: how Chute talks to Slurm (sbatch, squeue,
// scontrol; their answers come on stdout) and how the end-to-end tests drive the real
// `chute` binary (tests/support/cli_runner.hpp: deadlines, a kill at a moment the test
// recognises, stderr on a terminal). The child is started by spawn_child (spawn.hpp), safe
// for a caller with OpenMP threads.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace chute::provenance {

struct CapturedOutput {
  int status = 127;      // exit code, 128 + signal, or 127 if it could not be started
  bool started = false;  // false: it could not be started (err says why)
  int exit_code = -1;    // the exit status, or -1 if a signal ended it
  int signal = 0;        // the signal that ended it, if any
  bool killed = false;   // it was sent SIGKILL (deadline or kill_when) and died of it
  std::string out, err;  // everything it wrote to stdout / stderr
  double seconds = 0.0;  // wall time from spawn to exit
};

struct CaptureOptions {
  bool search_path = true;  // argv[0] searched in PATH; false: argv[0] is a path
  // SIGKILL once this has passed since the start.
  std::optional<std::chrono::milliseconds> deadline;
  // SIGKILL as soon as this returns true; called every couple of milliseconds with the
  // output so far.
  std::function<bool(const CapturedOutput& so_far)> kill_when;
  // Its stderr a pseudo-terminal instead of a pipe, as when a person watches it.
  bool stderr_tty = false;
};

// Runs argv with stdin from /dev/null, inheriting the environment, reads both outputs as
// they fill (a chatty program never blocks on a full pipe) and waits for it.
CapturedOutput run_captured(const std::vector<std::string>& argv,
                            const CaptureOptions& options = {});

// True if `program` is an executable file in PATH.
bool in_path(const std::string& program);

}  // namespace chute::provenance
