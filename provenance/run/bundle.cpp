#include "provenance/run/bundle.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <map>
#include <optional>
#include <set>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "provenance/run/stop_request.hpp"
#include "storage/bundle_format.hpp"
#include "storage/checkpoint.hpp"
#include "storage/errors.hpp"
#include "storage/event_log.hpp"
#include "storage/posix_io.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kManifest = "manifest";
constexpr std::string_view kEvents = "events.log";
constexpr std::string_view kProfiles = "profiles.h5";
constexpr std::string_view kObjects = "objects/";
constexpr std::string_view kSlices = "slices/";

std::vector<storage::CheckpointRef> chosen_checkpoints(const storage::RunStatus& status,
                                                       BundleCheckpoints which) {
  std::map<std::string, storage::CheckpointRef> by_address;
  for (const auto& c : status.checkpoints) by_address.emplace(c.address, c);
  std::vector<storage::CheckpointRef> refs;
  for (auto& [address, ref] : by_address) refs.push_back(ref);
  std::sort(refs.begin(), refs.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
  if (which == BundleCheckpoints::all || refs.size() <= 1) return refs;
  if (which == BundleCheckpoints::latest && !status.fork) return {refs.back()};
  if (refs.size() == 2) return refs;
  return {refs.front(), refs.back()};
}

// Writes `content` to `path`, creating the parent folders (staging only: the rename that
// publishes it is where durability matters).
void write_file(const fs::path& path, std::string_view content) {
  fs::create_directories(path.parent_path());
  storage::TempFile temp(path.parent_path());
  storage::write_all(temp.fd(), content.data(), content.size(), temp.path());
  temp.commit(path, 0644);
}

// The bytes of a run file, checked against the SHA-256 the run's log records (if any).
std::string read_recorded_file(const fs::path& path, const std::string& sha256,
                               const std::string& run_id) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw storage::CorruptDataError(path.string() + ": missing, but the event log of run " +
                                    run_id + " records it with SHA-256 " + sha256);
  std::string bytes = storage::read_whole_file(path);
  const std::string actual = core::sha256_hex(bytes);
  if (!sha256.empty() && actual != sha256)
    throw storage::CorruptDataError(path.string() + ": damaged or altered: its SHA-256 is " +
                                    actual + " but the event log of run " + run_id + " records " +
                                    sha256);
  return bytes;
}

// What a bundle's entries say, once staged.
struct Staged {
  std::optional<std::string> manifest;
  std::optional<std::string> events;
  std::vector<std::string> objects;    // addresses
  std::vector<std::string> run_files;  // "profiles.h5", "slices/..."
};

[[noreturn]] void refuse(const fs::path& bundle, const std::string& why) {
  throw storage::CorruptDataError("bundle " + bundle.string() + ": " + why +
                                  "; nothing was imported");
}

// Every consistency check of the class comment, on the staged copy.
storage::RunStatus verify_staged(const fs::path& bundle, const Staged& s, const fs::path& stage) {
  if (!s.manifest) refuse(bundle, "no manifest entry");
  if (!s.events) refuse(bundle, "no events.log entry");
  const std::string id = run_id(*s.manifest);
  const Manifest manifest =
      parse_canonical(*s.manifest, "bundle " + bundle.string() + ": manifest").manifest;

  const fs::path log_name = bundle / "events.log";
  storage::LogContents log = storage::parse_event_log(*s.events, log_name);
  if (!log.warning.empty()) refuse(bundle, "its event log has a torn tail (" + log.warning + ")");
  storage::RunStatus status;
  try {
    status = storage::fold(log.events);
  } catch (const storage::CorruptDataError& e) {
    refuse(bundle, std::string("its event log does not describe a run: ") + e.what());
  }
  if (status.run_id != id)
    refuse(bundle, "its log is of run " + status.run_id + " but its manifest hashes to " + id);
  if (status.manifest != *s.manifest)
    refuse(bundle, "its log's RunCreated manifest differs from the manifest entry");

  const storage::ObjectStore staged_objects(stage / "objects");
  // Every digest the log records for an address, not only the first: a log whose later
  // `checkpointed` record names another valid object of the run would otherwise import and
  // then fail `digest` (issue 28).
  std::multimap<std::string, std::string> digests_of;  // address -> each recorded digest
  for (const auto& c : status.checkpoints) digests_of.emplace(c.address, c.digest);
  for (const auto& address : s.objects) {
    if (starts_from_lammps_data(manifest) && address == manifest.initial.lammps_data_sha256) {
      staged_objects.get(address, "LAMMPS data start");  // re-hashed against its address
      continue;
    }
    const auto [first, last] = digests_of.equal_range(address);
    if (first == last) refuse(bundle, "object " + address + " is not a checkpoint of the run");
    // get() decompresses and re-hashes; decoding checks the message; the digest ties the
    // state to what the log says was stored.
    for (auto it = first; it != last; ++it) {
      try {
        storage::read_verified_checkpoint(staged_objects, address, it->second);
      } catch (const storage::CorruptDataError& e) {
        refuse(bundle, e.what());
      }
    }
  }

  std::map<std::string, std::string> slices;  // file -> recorded SHA-256
  for (const auto& sl : status.slices) slices[sl.output_file] = sl.sha256;
  const bool has_profiles = std::find(s.run_files.begin(), s.run_files.end(),
                                      std::string(kProfiles)) != s.run_files.end();
  if (!status.profiles_sha256.empty() && !has_profiles)
    refuse(bundle, "its log records profiles.h5 (SHA-256 " + status.profiles_sha256 +
                       ") but the bundle has no profiles.h5 entry");
  for (const auto& f : s.run_files) {
    if (f == kProfiles) {
      // Hashed before HDF5 reads a byte of it (see storage/profiles_integrity.hpp).
      try {
        storage::verify_file_sha256(stage / "run" / f, status.profiles_sha256, "its event log");
      } catch (const storage::CorruptDataError& e) {
        refuse(bundle, std::string("entry profiles.h5 is not the recorded file: ") + e.what());
      }
      const auto data = storage::read_profiles(stage / "run" / f, [] {
        storage::ReadOptions o;
        o.profiles_from_step = UINT64_MAX;  // the meta and series suffice to identify it
        return o;
      }());
      if (data.meta.run_id != id)
        refuse(bundle, "profiles.h5 is of run " + data.meta.run_id + ", not " + id);
    } else if (!slices.count(f)) {
      refuse(bundle, "entry " + f + " is not a slice the run's log records");
    } else {
      try {
        storage::verify_file_sha256(stage / "run" / f, slices.at(f), "its event log");
      } catch (const storage::CorruptDataError& e) {
        refuse(bundle, "entry " + f + " is not the recorded file: " + e.what());
      }
    }
  }
  return status;
}

bool object_intact(const storage::ObjectStore& objects, const std::string& address) {
  try {
    objects.get(address, "object");
    return true;
  } catch (const storage::CorruptDataError&) {
    return false;
  }
}

// Undoes, on a failed import, the store directories this import created, and nothing else:
// each is removed only while empty (rmdir), so a run, object or bundle another process put
// into a store this import created meanwhile is never touched (issue 28: the old guard's
// remove_all deleted other processes' finished runs).
class RootGuard {
 public:
  explicit RootGuard(const fs::path& root) {
    std::error_code ec;
    for (fs::path d = root; !d.empty() && !fs::exists(d, ec); d = d.parent_path()) {
      created_.push_back(d);  // innermost first
      if (d == d.parent_path()) break;
    }
    storage::make_directories_durably(root);
  }
  ~RootGuard() {
    if (done_) return;
    for (const auto& d : created_)
      if (::rmdir(d.c_str()) != 0) break;  // not empty: someone else's now
  }
  void done() { done_ = true; }

 private:
  std::vector<fs::path> created_;
  bool done_ = false;
};

// The checkpoints a store needs to hold for a run it lists as its own: the latest (what
// resume, digest and export --latest read) and, for a fork, its start (what reproduce of a
// fork reads). An export always carries them.
std::vector<storage::CheckpointRef> required_checkpoints(const storage::RunStatus& status) {
  return chosen_checkpoints(status, BundleCheckpoints::latest);
}

}  // namespace

ExportResult export_bundle(const storage::RunStore& store, const std::string& run_id,
                           const fs::path& out, const ExportOptions& options) {
  if (!store.has_run(run_id))
    throw storage::NotFoundError("no run " + run_id + " in store " + store.root().string());
  // A store this user cannot write (read-only mount, another user's) cannot hold the lock
  // file; nothing this user runs can write it either, so it is read without the lock.
  std::optional<storage::RunLock> lock;
  try {
    lock.emplace(store.lock_run(run_id));
  } catch (const storage::RunLockedError&) {
    throw;
  } catch (const std::exception&) {
    if (::access(store.run_directory(run_id).c_str(), W_OK) == 0) throw;
  }
  const fs::path events_path = store.events_path(run_id);
  std::string log = storage::read_whole_file(events_path);
  const storage::LogContents contents = storage::parse_event_log(log, events_path);
  log.resize(contents.valid_bytes);  // a torn tail is not part of the run's history
  const storage::RunStatus status = storage::fold(contents.events);

  ExportResult result;
  storage::BundleWriter writer(out);
  // A stop request (SIGTERM, Ctrl-C) is honoured between entries: the half-written
  // temporary is removed as the writer unwinds, and nothing is left in the -o folder.
  const auto stop_point = [&options] {
    if (options.stop_on_request && stop_signal() != 0) throw StopRequested{};
  };
  writer.add(kManifest, status.manifest);
  writer.add(kEvents, log);
  for (const auto& ref : chosen_checkpoints(status, options.checkpoints)) {
    stop_point();
    store.objects().get(ref.address, "checkpoint");  // never export damaged bytes
    writer.add(std::string(kObjects) + ref.address,
               storage::read_whole_file(store.objects().path_of(ref.address)));
    ++result.checkpoints;
  }
  // A data-file start travels with the run: reproduce needs it.
  const Manifest manifest = recorded_manifest(status);
  if (starts_from_lammps_data(manifest)) {
    const std::string& address = manifest.initial.lammps_data_sha256;
    store.objects().get(address, "LAMMPS data start");
    writer.add(std::string(kObjects) + address,
               storage::read_whole_file(store.objects().path_of(address)));
  }
  std::error_code ec;
  const fs::path profiles = store.profiles_path(run_id);
  // Never export damaged bytes: a file the log records must be there and match its hash.
  if (!status.profiles_sha256.empty() || fs::is_regular_file(profiles, ec)) {
    const std::string bytes = read_recorded_file(profiles, status.profiles_sha256, run_id);
    writer.add(kProfiles, bytes);
  }
  for (const auto& slice : status.slices) {
    stop_point();
    const fs::path file = store.run_directory(run_id) / slice.output_file;
    if (!slice.sha256.empty() || fs::is_regular_file(file, ec))
      writer.add(slice.output_file, read_recorded_file(file, slice.sha256, run_id));
  }
  stop_point();
  writer.commit();
  result.bytes = fs::file_size(out);
  return result;
}

namespace {

// A bundle must bring the checkpoints its run needs (or find them intact in the store), each
// matching every digest the log records for it: a bundle of manifest, log and profiles alone
// would import as `finished` and fail at the first `digest` or `resume` (issue 28).
void require_checkpoints(const fs::path& bundle, const storage::RunStatus& status,
                         const Staged& staged, const storage::RunStore& store) {
  if (status.finished && status.checkpoints.empty())
    refuse(bundle, "its log says the run finished but records no checkpoint");
  for (const auto& ref : required_checkpoints(status)) {
    const bool in_bundle =
        std::find(staged.objects.begin(), staged.objects.end(), ref.address) != staged.objects.end();
    if (in_bundle) continue;  // verified against every recorded digest
    if (!store.objects().contains(ref.address))
      refuse(bundle, "its log records the checkpoint " + ref.address + " at step " +
                         std::to_string(ref.step) +
                         ", which the bundle does not carry (and the store does not hold)");
    try {
      storage::read_verified_checkpoint(store.objects(), ref.address, ref.digest);
    } catch (const storage::CorruptDataError& e) {
      refuse(bundle, std::string("the store's copy of a checkpoint the bundle does not carry "
                                 "does not match its log: ") + e.what());
    }
  }
}

}  // namespace

ImportResult import_bundle(storage::RunStore& store, const fs::path& bundle) {
  std::error_code ec;
  if (!fs::exists(bundle, ec))
    throw storage::NotFoundError("bundle " + bundle.string() + ": no such file");
  if (!fs::is_regular_file(bundle, ec))
    throw storage::CorruptDataError("bundle " + bundle.string() +
                                    ": not a regular file (a bundle is a file chute export wrote)");
  RootGuard root_guard(store.root());
  // Staged inside the root, so publishing is a rename within one filesystem.
  ScratchDir stage("import", store.root());
  Staged staged;
  storage::read_bundle(bundle, [&](const std::string& name, std::string content) {
    if (name == kManifest) {
      if (staged.manifest) refuse(bundle, "two manifest entries");
      staged.manifest = std::move(content);
    } else if (!staged.manifest) {
      refuse(bundle, "the manifest is not its first entry");
    } else if (name == kEvents) {
      if (staged.events) refuse(bundle, "two events.log entries");
      staged.events = std::move(content);
    } else if (name.starts_with(kObjects)) {
      const std::string address = name.substr(kObjects.size());
      if (!core::is_sha256_hex(address))
        refuse(bundle, "entry " + name + " is not an object address");
      const storage::ObjectStore objects(stage.path() / "objects");
      write_file(objects.path_of(address), content);
      staged.objects.push_back(address);
    } else if (name == kProfiles || name.starts_with(kSlices)) {
      write_file(stage.path() / "run" / name, content);
      staged.run_files.push_back(name);
    } else {
      refuse(bundle, "unknown entry " + name);
    }
  });
  const storage::RunStatus status = verify_staged(bundle, staged, stage.path());
  require_checkpoints(bundle, status, staged, store);

  ImportResult result;
  result.run_id = status.run_id;
  const storage::ObjectStore staged_objects(stage.path() / "objects");
  for (const auto& address : staged.objects) {
    // A present object that no longer matches its address is replaced by the verified copy
    // (a rename: readers see the old or the new file, never a mix).
    if (store.objects().contains(address) && object_intact(store.objects(), address)) continue;
    const fs::path dest = store.objects().path_of(address);
    storage::make_directories_durably(dest.parent_path());
    fs::rename(staged_objects.path_of(address), dest);
    storage::fsync_directory(dest.parent_path());
    ++result.objects_added;
  }
  const fs::path run_dir = store.root() / "runs" / status.run_id;
  if (store.has_run(status.run_id)) {
    result.already_present = true;
  } else if (fs::exists(run_dir, ec)) {
    // Another import of the same run may have published it between the two checks (its
    // folder appears whole, by a rename): then it is here. Otherwise the folder is not one.
    if (!store.has_run(status.run_id))
      throw storage::StorageError("run directory " + run_dir.string() +
                                  " exists without an event log (a run being created, or "
                                  "left by a crash); remove it to import this bundle");
    result.already_present = true;
  } else {
    write_file(stage.path() / "run" / "events.log", *staged.events);
    storage::make_directories_durably(run_dir.parent_path());
    if (::rename((stage.path() / "run").c_str(), run_dir.c_str()) != 0) {
      const int err = errno;
      // Another import of the same run published first: the same verified bytes.
      if ((err == EEXIST || err == ENOTEMPTY) && store.has_run(status.run_id)) {
        result.already_present = true;
      } else {
        throw storage::StorageError("cannot publish the imported run as " + run_dir.string() +
                                    ": " + std::strerror(err) + "; nothing was imported");
      }
    }
    storage::fsync_directory(run_dir.parent_path());
  }
  root_guard.done();
  return result;
}

}  // namespace chute::provenance
