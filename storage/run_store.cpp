#include "storage/run_store.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <stdexcept>

#include "storage/atomic_file.hpp"
#include "storage/errors.hpp"

namespace chute::storage {
namespace {

constexpr const char* kDefaultStore = "chute-store";
constexpr const char* kEventsFile = "events.log";
constexpr const char* kProfilesFile = "profiles.h5";
constexpr const char* kLockFile = "lock";

bool is_lower_hex(std::string_view text) {
  return std::all_of(text.begin(), text.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

void require_run_id(std::string_view run_id) {
  if (!is_run_id(run_id)) {
    throw std::invalid_argument("not a run id (6 to 64 lowercase hex digits): '" +
                                std::string(run_id) + "'");
  }
}

}  // namespace

fs::path resolve_store_root(const std::optional<std::string>& store_flag) {
  if (store_flag) {
    if (store_flag->empty()) throw std::invalid_argument("--store was given an empty path");
    return fs::path(*store_flag);
  }
  if (const char* env = std::getenv("CHUTE_STORE"); env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  return fs::path(".") / kDefaultStore;
}

bool is_run_id(std::string_view text) {
  return text.size() >= kMinRunPrefix && text.size() <= 64 && is_lower_hex(text);
}

fs::path ActiveRun::profiles_path() const {
  return directory_ / kProfilesFile;
}

RunStore::RunStore(fs::path root, ZstdOptions object_options)
    : root_(std::move(root)), objects_(root_ / "objects", object_options) {}

fs::path RunStore::run_directory(std::string_view run_id) const {
  require_run_id(run_id);
  return root_ / "runs" / std::string(run_id);
}

fs::path RunStore::events_path(std::string_view run_id) const {
  return run_directory(run_id) / kEventsFile;
}
fs::path RunStore::profiles_path(std::string_view run_id) const {
  return run_directory(run_id) / kProfilesFile;
}
fs::path RunStore::lock_path(std::string_view run_id) const {
  return run_directory(run_id) / kLockFile;
}

bool RunStore::has_run(std::string_view run_id) const {
  std::error_code ec;
  return is_run_id(run_id) && fs::is_regular_file(events_path(run_id), ec);
}

bool RunStore::has_created_run(std::string_view run_id) const {
  return has_run(run_id) && !read_events(run_id).events.empty();
}

std::vector<std::string> RunStore::list_runs() const {
  std::vector<std::string> ids;
  std::error_code ec;
  const fs::path runs = root_ / "runs";
  if (!fs::is_directory(runs, ec)) return ids;
  for (const auto& entry : fs::directory_iterator(runs)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && has_run(name)) ids.push_back(name);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::string RunStore::resolve_run(std::string_view run_arg) const {
  std::string prefix(run_arg);
  std::transform(prefix.begin(), prefix.end(), prefix.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (prefix.empty() || !is_lower_hex(prefix)) {
    throw StorageError("'" + std::string(run_arg) + "' is not a run id: expected hex digits");
  }
  if (prefix.size() < kMinRunPrefix) {
    throw StorageError("run prefix '" + std::string(run_arg) + "' is too short: give at least " +
                       std::to_string(kMinRunPrefix) + " hex digits");
  }
  std::vector<std::string> matches;
  for (auto& id : list_runs()) {
    if (id == prefix) return id;
    if (id.starts_with(prefix)) matches.push_back(std::move(id));
  }
  if (matches.empty()) {
    throw NotFoundError("no run matches '" + std::string(run_arg) + "' in store " + root_.string());
  }
  if (matches.size() > 1) {
    std::string message = "run prefix '" + std::string(run_arg) + "' is ambiguous; it matches:";
    for (const auto& id : matches) message += "\n  " + id;
    throw StorageError(message);
  }
  return matches.front();
}

RunLock RunStore::lock_run(std::string_view run_id) const {
  const fs::path dir = run_directory(run_id);
  make_directories_durably(dir);
  const fs::path file = dir / kLockFile;
  UniqueFd fd = open_or_throw(file, O_RDWR | O_CREAT, 0644);
  if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) throw_errno("cannot lock", file);
    std::string holder;
    try {
      holder = read_whole_file(file);
    } catch (const StorageError&) {
    }
    while (!holder.empty() && std::isspace(static_cast<unsigned char>(holder.back())))
      holder.pop_back();
    throw RunLockedError("run " + std::string(run_id) + " is being written by another process" +
                         (holder.empty() ? "" : " (pid " + holder + ")") + "; lock " +
                         file.string());
  }
  // Record the holder for the message above; informational, so failures are ignored.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd.get(), 0) == 0) {
    [[maybe_unused]] ssize_t n = ::pwrite(fd.get(), pid.data(), pid.size(), 0);
  }
  return RunLock(std::string(run_id), std::move(fd));
}

ActiveRun RunStore::create_run(std::string_view run_id, std::string_view canonical_manifest) {
  RunLock lock = lock_run(run_id);
  // The log appears with its first record in it: a reader (a status, a sweep's watcher)
  // never sees a run with an empty log.
  const fs::path file = events_path(run_id);
  if (fs::exists(file) && !read_event_log(file).events.empty()) {
    throw StorageError("run " + std::string(run_id) + " already exists in store " + root_.string());
  }
  // A creation killed midway left its temporary log. Every writer in a run's directory
  // holds the run's lock, which this process now holds: a temporary there belongs to a
  // process that died, however young it is (a kill and a retry can be a second apart).
  remove_abandoned_temporaries(run_directory(run_id), /*min_age_s=*/0.0);
  EventLog log =
      EventLog::create(file, RunCreated{std::string(run_id), std::string(canonical_manifest)});
  objects_.remove_abandoned_temporaries();
  return ActiveRun(std::move(lock), std::move(log), run_directory(run_id));
}

ActiveRun RunStore::open_run(std::string_view run_id) {
  if (!has_run(run_id)) {
    throw NotFoundError("no run " + std::string(run_id) + " in store " + root_.string());
  }
  RunLock lock = lock_run(run_id);
  EventLog log = EventLog::open(events_path(run_id));
  try {
    fold(log.events());
  } catch (const CorruptDataError& e) {
    throw CorruptDataError("event log " + log.path().string() + ": " + e.what());
  }
  objects_.remove_abandoned_temporaries();
  return ActiveRun(std::move(lock), std::move(log), run_directory(run_id));
}

LogContents RunStore::read_events(std::string_view run_id) const {
  if (!has_run(run_id)) {
    throw NotFoundError("no run " + std::string(run_id) + " in store " + root_.string());
  }
  return read_event_log(events_path(run_id));
}

RunStatus RunStore::status(std::string_view run_id) const {
  LogContents contents = read_events(run_id);
  try {
    return fold(contents.events);
  } catch (const CorruptDataError& e) {
    throw CorruptDataError("event log " + events_path(run_id).string() + ": " + e.what());
  }
}

}  // namespace chute::storage
