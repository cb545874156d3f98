// Running commands as child processes, at most N at a time (`chute sweep` runs one
// `chute run` per point this way).
//
// Each child's stdout and stderr go to its own log file, so N progress displays do not
// interleave. Children get SIGKILL when this process dies (PR_SET_PDEATHSIG): a sweep
// killed with -9 leaves no orphan still writing a run, only unfinished runs that the
// repeated sweep resumes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace chute::provenance {

struct ChildCommand {
  std::vector<std::string> argv;  // argv[0] is the program's name as it sees it
  std::filesystem::path log;      // receives stdout and stderr (created or truncated)
};

// The status of a command that was never started because a stop was requested.
constexpr int kNotStarted = -1;

// Runs `commands` with `program` (a path, not searched in PATH), at most `jobs` at once,
// in order. Returns each one's exit status: its exit code, or 128 + the signal that ended
// it, or 127 if it could not be started. `started` and `finished` (optional) are called
// with the command's index as that happens.
//
// `stop` (optional) is polled a few times a second: once it returns true, every running
// child gets SIGTERM (a `chute run` then writes a checkpoint and exits 143) and no further
// command starts (their status is kNotStarted). A campaign's wall-time budget and a
// Ctrl-C of the campaign itself stop its runs this way.
std::vector<int> run_children(const std::filesystem::path& program,
                              const std::vector<ChildCommand>& commands, std::size_t jobs,
                              const std::function<void(std::size_t)>& started = {},
                              const std::function<void(std::size_t, int)>& finished = {},
                              const std::function<bool()>& stop = {});

// The last `lines` lines of a file (for reporting a failed child); empty if unreadable.
std::string tail_of_file(const std::filesystem::path& file, std::size_t lines);

}  // namespace chute::provenance
