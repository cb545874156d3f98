// Shared fixtures of the end-to-end run-store tests (tests/test_e2e_store_*.cpp): the real
// `chute` binary (CHUTE_BINARY) runs small manifests (tests/manifests/e2e_*.toml) into
// scratch stores, and these helpers run it and look at what it wrote. The libraries are
// used only to look (decode a checkpoint, verify an object), never to produce it.
//
// Inline functions in a named namespace, not static ones: the reference runs are built
// once per test process, shared by every file (one function-local static each).
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/sha256.hpp"
#include "storage/event_log.hpp"
#include "storage/run_store.hpp"

#include "cli_runner.hpp"
#include "storage_fixtures.hpp"

namespace chute::test::e2e_store {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Far above any run here (a few seconds each); only a hung process reaches it.
inline constexpr std::chrono::milliseconds kCommandDeadline = 300s;

inline fs::path manifest(const std::string& name) {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / name;
}

inline CommandResult run_chute(std::vector<std::string> args,
                               std::chrono::milliseconds deadline = kCommandDeadline,
                               bool stderr_tty = false, const test::KillCondition& kill_when = {}) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, deadline, stderr_tty, kill_when);
}

// The digest `chute run` / `chute resume` print as their last stdout line.
inline std::string printed_digest(const CommandResult& r) {
  const std::string line = r.last_out_line();
  INFO(r.describe());
  REQUIRE(line.size() == 7 + 64);
  REQUIRE(line.rfind("digest ", 0) == 0);
  REQUIRE(core::is_sha256_hex(line.substr(7)));
  return line.substr(7);
}

// The id from the first stdout line of run/resume: "run <id> finished|stopped at step N".
inline std::string printed_run_id(const CommandResult& r) {
  std::istringstream in(r.out);
  std::string word, id;
  in >> word >> id;
  INFO(r.describe());
  REQUIRE(word == "run");
  REQUIRE(core::is_sha256_hex(id));
  return id;
}

inline std::string read_bytes(const fs::path& file) {
  return test::read_file(file);
}

inline void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

// "" if equal, else where they first differ: a readable failure for 100 kB files.
inline std::string byte_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  const auto n = std::min(a.size(), b.size());
  std::size_t i = 0;
  while (i < n && a[i] == b[i]) ++i;
  return "sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
         ", first difference at byte " + std::to_string(i);
}

// Byte offsets of the frames of an event log (u32 payload length, two CRCs, payload).
inline std::vector<std::size_t> frame_starts(const std::string& log) {
  std::vector<std::size_t> starts;
  std::size_t at = 0;
  while (at + storage::kFrameHeaderBytes <= log.size()) {
    starts.push_back(at);
    const auto* u = reinterpret_cast<const unsigned char*>(log.data() + at);
    const std::uint32_t length = std::uint32_t{u[0]} | std::uint32_t{u[1]} << 8 |
                                 std::uint32_t{u[2]} << 16 | std::uint32_t{u[3]} << 24;
    at += storage::kFrameHeaderBytes + length;
  }
  REQUIRE(at == log.size());
  return starts;
}

// A store copied as a whole: the damage tests each spoil their own copy.
inline void copy_store(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

// A run's lock file holds the pid of its last writer, rewritten by every process that
// takes the lock: the one byte-level change a refused `resume` is allowed to make.
inline bool is_lock_file(const std::string& relative) {
  return fs::path(relative).filename() == "lock";
}

// A finished (or stopped) run in its own store, kept for the whole test process so that
// the test cases share the seconds it costs.
struct StoredRun {
  ScratchDir dir;
  fs::path store;
  std::string id, digest, profiles;
  storage::RunStatus status;
  std::vector<storage::Event> events;
  CommandResult result;
};

inline std::unique_ptr<StoredRun> make_run(const std::string& manifest_name,
                                           const std::vector<std::string>& extra_args) {
  auto run = std::make_unique<StoredRun>();
  run->store = run->dir.path() / "store";
  std::vector<std::string> args = {"run", manifest(manifest_name).string(), "--store",
                                   run->store.string()};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  run->result = run_chute(args);
  INFO(run->result.describe());
  REQUIRE(run->result.exit_code == 0);
  run->id = printed_run_id(run->result);
  run->digest = printed_digest(run->result);
  const storage::RunStore store(run->store);
  run->status = store.status(run->id);
  run->events = store.read_events(run->id).events;
  if (run->status.finished) run->profiles = read_bytes(store.profiles_path(run->id));
  return run;
}

// The uninterrupted run of a manifest with one thread: what every other way of running
// it must reproduce.
inline const StoredRun& reference(const std::string& manifest_name) {
  static std::map<std::string, std::unique_ptr<StoredRun>> runs;
  auto& run = runs[manifest_name];
  if (!run) run = make_run(manifest_name, {"--threads", "1"});
  REQUIRE(run->status.finished);
  return *run;
}

// e2e_flow.toml stopped after 1400 flowing steps (checkpoints at the settled start, two on
// the schedule and one where it stopped): the store the damage tests spoil.
inline const StoredRun& stopped_flow_run() {
  static std::unique_ptr<StoredRun> run;
  if (!run) run = make_run("e2e_flow.toml", {"--steps", "1400"});
  REQUIRE_FALSE(run->status.finished);
  return *run;
}

// The run is complete and is the reference's in every recorded bit.
inline void require_same_finished_run(const fs::path& root, const StoredRun& ref) {
  const storage::RunStore store(root);
  const storage::RunStatus status = store.status(ref.id);
  REQUIRE(status.finished);
  REQUIRE(status.finished_at->step == ref.status.finished_at->step);
  REQUIRE(status.finished_at->digest == ref.digest);
  REQUIRE(status.conflicting_steps.empty());
  REQUIRE(byte_difference(read_bytes(store.profiles_path(ref.id)), ref.profiles) == "");
  // The last canonical rewrite replaced any temporary an interrupted one left.
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(store.run_directory(ref.id)))
    files.insert(entry.path().filename().string());
  REQUIRE(files == std::set<std::string>{"events.log", "lock", "profiles.h5"});
}

}  // namespace chute::test::e2e_store
