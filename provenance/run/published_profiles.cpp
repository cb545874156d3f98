#include "provenance/run/published_profiles.hpp"

#include <fcntl.h>

#include "storage/atomic_file.hpp"
#include "storage/errors.hpp"
#include "storage/posix_io.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace fs = std::filesystem;

namespace {

std::string sha_or_empty(const fs::path& path) {
  try {
    return storage::file_sha256(path);
  } catch (const storage::NotFoundError&) {
    return {};
  }
}

}  // namespace

fs::path PublishedProfiles::staged_path(const fs::path& path) {
  return path.parent_path() /
         (std::string(storage::TempFile::kPrefix) + path.filename().string() + ".next");
}

PublishedProfiles::PublishedProfiles(fs::path path, storage::ProfilesWriter writer)
    : path_(std::move(path)), meta_(writer.meta()), reference_(writer.segregation_reference()) {
  writer.close();
}

void PublishedProfiles::append_profile(const experiments::TimedProfile& sample) {
  if (!reference_) reference_ = sample.segregation.index;
  profiles_.push_back(sample);
}

void PublishedProfiles::append_kinetic_energy(const experiments::KineticEnergySample& sample) {
  energies_.push_back(sample);
}

fs::path PublishedProfiles::stage() {
  const fs::path staged = staged_path(path_);
  try {
    fs::copy_file(path_, staged, fs::copy_options::overwrite_existing);
    {
      storage::ProfilesWriter w = storage::ProfilesWriter::open(staged);
      for (const auto& p : profiles_) w.append_profile(p);
      for (const auto& e : energies_) w.append_kinetic_energy(e);
      w.close();
    }
    // Durable before a record names its hash.
    storage::UniqueFd fd = storage::open_or_throw(staged, O_RDONLY);
    storage::fsync_or_throw(fd.get(), staged);
  } catch (...) {
    discard_staged();  // no record names it yet
    throw;
  }
  profiles_.clear();
  energies_.clear();
  return staged;
}

std::string PublishedProfiles::publish() {
  return storage::file_sha256(stage());
}

void PublishedProfiles::discard_staged() {
  std::error_code ec;
  fs::remove(staged_path(path_), ec);
}

void PublishedProfiles::commit() {
  storage::rename_durably(staged_path(path_), path_);
}

void PublishedProfiles::close() {
  if (profiles_.empty() && energies_.empty()) return;
  stage();
  commit();
}

PublishedProfiles resume_profiles(const fs::path& path, const storage::CheckpointRef& ref,
                                  const storage::RunStatus& status) {
  if (ref.profiles_sha256.empty())
    return PublishedProfiles(path, storage::ProfilesWriter::resume(path, ref.step));
  const fs::path staged = PublishedProfiles::staged_path(path);
  std::string actual = sha_or_empty(path);
  if (actual != ref.profiles_sha256 && sha_or_empty(staged) == ref.profiles_sha256) {
    // Killed after the checkpoint's record, before its rename: finish the rename.
    storage::rename_durably(staged, path);
    actual = ref.profiles_sha256;
  }
  if (actual == ref.profiles_sha256)
    return PublishedProfiles(path, storage::ProfilesWriter::open(path));
  // Killed in finish() after the finished file was published: verified, so HDF5 may read
  // it, and resume() drops its summary.
  if (!actual.empty() && actual == status.profiles_sha256)
    return PublishedProfiles(path, storage::ProfilesWriter::resume(path, ref.step));
  throw storage::ProfilesError(path.string() +
                               (actual.empty() ? " is missing" : " has SHA-256 " + actual) +
                               " but the checkpoint at step " + std::to_string(ref.step) +
                               " recorded " + ref.profiles_sha256);
}

}  // namespace chute::provenance
