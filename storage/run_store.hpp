// The run store: a directory holding every run's event log and profiles plus the shared
// object store.
//
//   <root>/objects/ab/cdef...     content-addressed objects (checkpoints)
//   <root>/runs/<id>/events.log   the run's append-only event log
//   <root>/runs/<id>/profiles.h5  the run's HDF5 profiles
//   <root>/runs/<id>/lock         flock'ed by the one process allowed to write the run
//
// Nothing is created until something is written, so read-only commands leave no trace.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/event_log.hpp"
#include "storage/object_store.hpp"
#include "storage/posix_io.hpp"
#include "storage/run_status.hpp"

namespace chute::storage {

// The store a command uses: the --store flag if given, else $CHUTE_STORE if set and
// non-empty, else ./chute-store. An explicitly empty flag is std::invalid_argument.
fs::path resolve_store_root(const std::optional<std::string>& store_flag);

// Fewest hex digits accepted when naming a run by prefix.
inline constexpr std::size_t kMinRunPrefix = 6;

// Run ids are lowercase hex (a SHA-256 of the manifest), 6 to 64 digits.
bool is_run_id(std::string_view text);

// Exclusive right to write one run, held until destruction (or process exit: flock locks
// die with their process, so a crashed writer never leaves a run locked).
class RunLock {
 public:
  RunLock(RunLock&&) noexcept = default;
  RunLock& operator=(RunLock&&) noexcept = default;
  const std::string& run_id() const { return run_id_; }

 private:
  friend class RunStore;
  RunLock(std::string run_id, UniqueFd fd) : run_id_(std::move(run_id)), fd_(std::move(fd)) {}
  std::string run_id_;
  UniqueFd fd_;
};

// A run opened for writing: its lock and its event log.
class ActiveRun {
 public:
  const std::string& id() const { return lock_.run_id(); }
  const fs::path& directory() const { return directory_; }
  fs::path profiles_path() const;
  EventLog& log() { return log_; }
  const EventLog& log() const { return log_; }
  // Non-empty if opening dropped a torn final record (print it as a warning).
  const std::string& recovery_warning() const { return log_.recovery_warning(); }
  // Appends one event (sequence number and time are assigned); see EventLog::append.
  const Event& append(EventBody body) { return log_.append(std::move(body)); }
  RunStatus status() const { return fold(log_.events()); }

 private:
  friend class RunStore;
  ActiveRun(RunLock lock, EventLog log, fs::path directory)
      : lock_(std::move(lock)), log_(std::move(log)), directory_(std::move(directory)) {}
  RunLock lock_;
  EventLog log_;
  fs::path directory_;
};

class RunStore {
 public:
  explicit RunStore(fs::path root, ZstdOptions object_options = {});

  const fs::path& root() const { return root_; }
  ObjectStore& objects() { return objects_; }
  const ObjectStore& objects() const { return objects_; }

  fs::path run_directory(std::string_view run_id) const;
  fs::path events_path(std::string_view run_id) const;
  fs::path profiles_path(std::string_view run_id) const;
  fs::path lock_path(std::string_view run_id) const;

  // A run exists once its directory holds an event log.
  bool has_run(std::string_view run_id) const;
  // And it was created once that log holds its RunCreated record: a log without a single
  // event is a creation killed before it, not a run to resume (create_run reuses it).
  bool has_created_run(std::string_view run_id) const;
  // Ids of all runs, sorted.
  std::vector<std::string> list_runs() const;

  // The one run whose id starts with run_arg (at least kMinRunPrefix hex digits, any case);
  // an exact id always wins. Errors: not hex or too short (StorageError), no match
  // (NotFoundError), several matches (StorageError listing them).
  std::string resolve_run(std::string_view run_arg) const;

  // Takes the run's writer lock without waiting; RunLockedError naming the run (and the
  // holder's pid) if another holder has it. Creates the run directory if needed.
  RunLock lock_run(std::string_view run_id) const;

  // Creates a run (directory, lock, log) and records RunCreated. StorageError if the run
  // already has events. A directory left by a creation that crashed before its first record
  // is reused.
  ActiveRun create_run(std::string_view run_id, std::string_view canonical_manifest);

  // Opens an existing run for writing (resume, fork bookkeeping): takes the lock, repairs a
  // torn log tail, checks that the log describes a run.
  ActiveRun open_run(std::string_view run_id);

  // Reads a run's events without locking or repairing anything (`chute log`, status).
  LogContents read_events(std::string_view run_id) const;
  // fold(read_events(run_id).events), with the log's file named in errors.
  RunStatus status(std::string_view run_id) const;

 private:
  fs::path root_;
  ObjectStore objects_;
};

}  // namespace chute::storage
