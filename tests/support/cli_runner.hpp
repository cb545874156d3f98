// Helpers for the end-to-end tests, which drive the real `chute` binary: run a command with
// a deadline (and SIGKILL it when the deadline passes, which doubles as "kill -9 after a
// delay") and capture its output (through provenance's spawner), and snapshot directory trees to
// prove a command left a store exactly as it found it. Scratch directories are
// storage_fixtures.hpp's ScratchDir.
#pragma once

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "provenance/batch/captured_command.hpp"
#include "storage_fixtures.hpp"

namespace chute::test {

namespace fs = std::filesystem;

// What a command did: provenance::CapturedOutput (exit code, signal, killed, out, err,
// seconds), with what the tests read off it.
struct CommandResult : provenance::CapturedOutput {
  // The last non-empty line of stdout (where `chute run` prints its digest).
  std::string last_out_line() const {
    std::istringstream in(out);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return last;
  }
  // For assertion messages: enough to see what went wrong without a debugger.
  std::string describe() const {
    std::ostringstream s;
    s << "exit " << exit_code << " signal " << signal << (killed ? " (killed)" : "") << " after "
      << seconds << " s\n--- stdout ---\n"
      << out << "--- stderr ---\n"
      << err;
    return s.str();
  }
};

// Runs argv[0] (a path, not searched in PATH) with argv through Chute's one spawner
// (provenance/batch/captured_command.hpp), inheriting the environment, with stdin from
// /dev/null. If it has not exited `deadline` after the start it is sent SIGKILL
// (result.killed); so it is as soon as `kill_when`, if given, returns true: it is called
// every couple of milliseconds with the output so far, to kill at a moment the test
// recognises (a line on stderr, a file appearing) rather than at a guessed time. With
// stderr_tty its stderr is a pseudo-terminal instead of a pipe, as when a person watches it
// (`chute` draws its progress differently there).
using KillCondition = std::function<bool(const provenance::CapturedOutput& so_far)>;
inline CommandResult run_command(const std::vector<std::string>& argv,
                                 std::chrono::milliseconds deadline, bool stderr_tty = false,
                                 const KillCondition& kill_when = {}) {
  if (argv.empty()) throw std::invalid_argument("run_command: empty argv");
  provenance::CaptureOptions o;
  o.search_path = false;
  o.deadline = deadline;
  o.kill_when = kill_when;
  o.stderr_tty = stderr_tty;
  CommandResult r;
  static_cast<provenance::CapturedOutput&>(r) = provenance::run_captured(argv, o);
  if (!r.started) throw std::runtime_error(r.err);
  return r;
}

// The files of a directory tree: relative path -> "dir" or "file <mode> <bytes>", so two
// snapshots are equal iff names, kinds, permissions and contents all are. nullopt if root
// does not exist (a command that must not write may not create it either). Paths for which
// `contents_ignored` is true are recorded by name and kind only.
using TreeSnapshot = std::map<std::string, std::string>;
inline std::optional<TreeSnapshot> snapshot_directory(
    const fs::path& root, const std::function<bool(const std::string&)>& contents_ignored = {}) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return std::nullopt;
  TreeSnapshot tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string rel = fs::relative(entry.path(), root).string();
    if (entry.is_directory()) {
      tree[rel] = "dir";
      continue;
    }
    if (contents_ignored && contents_ignored(rel)) {
      tree[rel] = "file";
      continue;
    }
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    tree[rel] = "file " + std::to_string(static_cast<unsigned>(entry.status().permissions())) +
                " " + bytes.str();
  }
  return tree;
}

}  // namespace chute::test
