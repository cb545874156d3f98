#include "provenance/published_profiles.hpp"

#include "storage/profiles_integrity.hpp"

namespace chute::provenance {

PublishedProfiles::PublishedProfiles(std::filesystem::path path, storage::ProfilesWriter writer)
    : path_(std::move(path)), writer_(std::move(writer)) {
  reference_ = writer_->segregation_reference();
}

void PublishedProfiles::append_profile(const experiments::TimedProfile& sample) {
  if (!reference_) reference_ = sample.segregation.index;
  profiles_.push_back(sample);
}

void PublishedProfiles::append_kinetic_energy(const experiments::KineticEnergySample& sample) {
  energies_.push_back(sample);
}

void PublishedProfiles::write_held() {
  // Only after a publish() that failed (a full disk): the run has already stopped.
  if (!writer_) throw storage::ProfilesError(path_.string() + ": not open after a failed write");
  for (const auto& p : profiles_) writer_->append_profile(p);
  for (const auto& e : energies_) writer_->append_kinetic_energy(e);
  profiles_.clear();
  energies_.clear();
}

std::string PublishedProfiles::publish() {
  write_held();
  // Closed, so every byte HDF5 will write for these samples is on disk before hashing.
  writer_->close();
  writer_.reset();
  std::string sha = storage::file_sha256(path_);
  writer_.emplace(storage::ProfilesWriter::open(path_));
  return sha;
}

void PublishedProfiles::close() {
  write_held();
  writer_->close();
}

PublishedProfiles resume_profiles(const std::filesystem::path& path,
                                  const storage::CheckpointRef& ref) {
  if (ref.profiles_sha256.empty())
    return PublishedProfiles(path, storage::ProfilesWriter::resume(path, ref.step));
  std::string actual;
  try {
    actual = storage::file_sha256(path);
  } catch (const storage::NotFoundError&) {
    throw storage::ProfilesError(path.string() + " is missing");
  }
  if (actual != ref.profiles_sha256)
    throw storage::ProfilesError(path.string() + " has SHA-256 " + actual +
                                 " but the checkpoint at step " + std::to_string(ref.step) +
                                 " recorded " + ref.profiles_sha256);
  return PublishedProfiles(path, storage::ProfilesWriter::open(path));
}

std::string finished_profiles_sha256(const std::filesystem::path& path) {
  return storage::file_sha256(path);
}

}  // namespace chute::provenance
