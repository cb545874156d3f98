// Starting a child process: the one place Chute forks and execs. Its three users want
// different plumbing: captured commands (Slurm's tools, the end-to-end tests) read the
// child's stdout and stderr from pipes; a sweep's or campaign's child runs write both to a
// log file and die with their parent; the figure scripts inherit the terminal.
//
// fork + exec with only async-signal-safe calls in between (dup2, open, prctl, execv,
// write, _exit), so a caller that has OpenMP threads is safe: everything the child needs
// (argv, the program's resolved path, file names) is built before the fork. An exec that
// fails is reported to the parent through a close-on-exec pipe, so "could not be started"
// is told apart from a program that ran and exited 127.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace chute::provenance {

struct ChildSpec {
  std::vector<std::string> argv;  // argv[0]: the program's name as it sees it
  std::string program;            // the file to execute; empty: argv[0]
  bool search_path = false;       // look `program` up in PATH (before forking)
  bool stdin_null = false;        // stdin from /dev/null instead of this process's
  int stdout_fd = -1;             // >= 0: becomes the child's stdout
  int stderr_fd = -1;             // >= 0: becomes the child's stderr
  std::string output_file;        // set: stdout and stderr both to this file (truncated)
  bool die_with_parent = false;   // SIGKILL when this process dies (PR_SET_PDEATHSIG)
};

struct Spawned {
  pid_t pid = -1;  // the running child; -1 if it could not be started
  int error = 0;   // why not (an errno value), 0 when it started
};

// Starts the child and returns at once (the caller waits for it). Never throws for a
// program that cannot be started: that is Spawned::error.
Spawned spawn_child(const ChildSpec& spec);

// The file PATH names for `program` (the first executable one), or "" if none; a name
// with a '/' is returned as it is.
std::string find_in_path(const std::string& program);

}  // namespace chute::provenance
