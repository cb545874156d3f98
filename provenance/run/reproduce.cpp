#include "provenance/run/reproduce.hpp"

#include <map>
#include <set>
#include <stdexcept>

#include "provenance/run/bundle.hpp"
#include "storage/event_log.hpp"
#include "storage/posix_io.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {

std::optional<std::string> code_difference(const BuildInfo& recorded, const BuildInfo& current) {
  std::string fields;
  auto check = [&](const char* name, const std::string& a, const std::string& b) {
    if (a != b) fields += std::string(fields.empty() ? "" : "; ") + name + " " + a + " vs " + b;
  };
  check("commit", recorded.commit + (recorded.dirty ? "-dirty" : ""),
        current.commit + (current.dirty ? "-dirty" : ""));
  check("engine", recorded.engine_version, current.engine_version);
  check("compiler", recorded.compiler, current.compiler);
  check("flags", "\"" + recorded.flags + "\"", "\"" + current.flags + "\"");
  check("capnp", recorded.capnp_version, current.capnp_version);
  check("hdf5", recorded.hdf5_version, current.hdf5_version);
  check("zstd", recorded.zstd_version, current.zstd_version);
  if (fields.empty()) return std::nullopt;
  return "the run was recorded by another build than this binary (recorded vs this: " + fields +
         ")";
}

namespace {

// Reproduces the run whose log folds to `status`. `objects` holds what a fork or a
// data-file start needs (null for a record that carries no objects).
ReproduceReport reproduce_status(const storage::RunStatus& status,
                                 const storage::ObjectStore* objects, const std::string& source,
                                 const ReproduceOptions& options) {
  const std::string& run_id = status.run_id;
  const CanonicalRecord record = recorded_record(status);

  ReproduceReport report;
  report.run_id = status.run_id;
  report.conflicting_steps = status.conflicting_steps;
  report.code_difference = code_difference(record.code, build_info());
  std::map<std::uint64_t, std::string> recorded;  // the first digest recorded at each step
  for (const auto& d : status.digests) recorded.emplace(d.step, d.digest);
  report.recorded_steps = recorded.size();
  if (recorded.empty())
    throw std::runtime_error("run " + run_id +
                             " has no recorded digest yet (no checkpoint): nothing to compare");
  const std::uint64_t last = recorded.rbegin()->first;

  ScratchDir scratch("reproduce", options.scratch_parent);
  storage::RunStore scratch_store(scratch.path() / "store");
  const bool needs_object = record.fork || starts_from_lammps_data(record.manifest);
  if (needs_object && !objects)
    throw storage::NotFoundError(source + ": run " + run_id +
                                 (record.fork ? " is a fork" : " starts from a data file") +
                                 ", whose start state is not in a published record; reproduce "
                                 "it from its bundle (chute export) or its store");
  if (record.fork) {
    // The fork's first state; get() re-hashes it, so a damaged object is reported here.
    const auto bytes = objects->get(record.fork->parent_checkpoint, "fork start checkpoint");
    scratch_store.objects().put(bytes.view());
  } else if (starts_from_lammps_data(record.manifest)) {
    const auto bytes =
        objects->get(record.manifest.initial.lammps_data_sha256, "LAMMPS data start");
    scratch_store.objects().put(bytes.view());
  }
  DriverOptions d;
  d.until_flow_time = options.until_flow_time;
  d.progress = options.progress;
  d.notice = options.notice;
  for (const auto& [step, digest] : recorded) d.digest_steps.push_back(step);
  std::set<std::uint64_t> compared;
  d.on_digest = [&](std::uint64_t step, const std::string& digest) {
    if (step > last) return false;
    const auto it = recorded.find(step);
    if (it == recorded.end() || !compared.insert(step).second) return step < last;
    if (it->second != digest) {
      report.mismatch = DigestMismatch{step, it->second, digest};
      return false;
    }
    return step < last;
  };
  const RunResult reached = start_recorded_run(scratch_store, status.manifest, d);
  report.compared_steps = compared.size();
  if (options.until_flow_time) {
    std::size_t within = 0;
    for (const auto& entry : recorded) within += entry.first <= reached.step ? 1 : 0;
    report.recorded_until = within;
  }
  report.reached_step = reached.step;
  // A finished original and a reproduction that finished too: their canonical profiles
  // files hold the same samples, so they must be the same bytes. Not for a fork: its file
  // starts with its parent's samples, which the scratch store does not have.
  const storage::RunStatus again = scratch_store.status(run_id);
  if (!report.mismatch && !record.fork && status.finished && again.finished &&
      !status.profiles.empty() && !again.profiles.empty() &&
      !status.profiles.back().sha256.empty() &&
      status.profiles.back().sha256 != again.profiles.back().sha256)
    report.profiles_mismatch = DigestMismatch{
        again.profiles.back().to_step, status.profiles.back().sha256, again.profiles.back().sha256};
  return report;
}


}  // namespace

ReproduceReport reproduce_run(const storage::RunStore& store, const std::string& run_id,
                              const ReproduceOptions& options) {
  const storage::RunStatus status = store.status(run_id);
  // The original's profiles are part of what it claims: a damaged file is reported first.
  storage::verify_run_profiles(store.profiles_path(run_id), status);
  return reproduce_status(status, &store.objects(), "run " + run_id, options);
}

ReproduceReport reproduce_record(const std::filesystem::path& folder,
                                 const ReproduceOptions& options) {
  const std::filesystem::path log_path = folder / "events.log";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(log_path, ec))
    throw storage::NotFoundError(folder.string() +
                                 ": no events.log (a published record is a folder holding a "
                                 "run's manifest.toml and events.log)");
  const std::string log = storage::read_whole_file(log_path);
  const storage::LogContents contents = storage::parse_event_log(log, log_path);
  // A published log is written whole (campaign publish, export): a torn tail there is
  // damage, not a crash in progress, and verifying the records before it would hide that
  // the record's history is not what was published (issue 28).
  if (!contents.warning.empty())
    throw storage::CorruptDataError(
        "a published record's log is damaged: " + contents.warning +
        "; its last record is lost, so the record cannot be verified (restore " +
        log_path.string() + " from where it was published)");
  const storage::RunStatus status = storage::fold(contents.events);
  if (run_id(status.manifest) != status.run_id)
    throw storage::CorruptDataError(log_path.string() + ": its RunCreated manifest does not hash "
                                    "to its run id " + status.run_id);
  const std::filesystem::path manifest = folder / "manifest.toml";
  if (std::filesystem::is_regular_file(manifest, ec) &&
      storage::read_whole_file(manifest) != status.manifest)
    throw storage::CorruptDataError(manifest.string() + ": not the manifest " +
                                    log_path.string() + " records (run " + status.run_id + ")");
  return reproduce_status(status, nullptr, folder.string(), options);
}

ReproduceReport reproduce_bundle(const std::filesystem::path& bundle,
                                 const ReproduceOptions& options) {
  ScratchDir source("reproduce-source", options.scratch_parent);
  storage::RunStore source_store(source.path() / "store");
  const ImportResult imported = import_bundle(source_store, bundle);
  return reproduce_run(source_store, imported.run_id, options);
}

}  // namespace chute::provenance
