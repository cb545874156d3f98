// The run driver's profiles.h5 writer. Samples are held in memory between checkpoints and
// written, with the file closed and hashed, only when a checkpoint publishes them. So the
// file on disk is, at any moment outside a checkpoint write, exactly the file whose SHA-256
// the last Checkpointed record holds: a resume can verify it byte for byte before any HDF5
// call, and a file that does not match is damage, not a run killed between checkpoints.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "storage/profiles_h5.hpp"
#include "storage/run_status.hpp"

namespace chute::provenance {

class PublishedProfiles {
 public:
  // `writer` is open on the file at `path`.
  PublishedProfiles(std::filesystem::path path, storage::ProfilesWriter writer);

  // Held until publish() or close().
  void append_profile(const experiments::TimedProfile& sample);
  void append_kinetic_energy(const experiments::KineticEnergySample& sample);

  // Writes the held samples, closes the file, hashes it and reopens it for appending.
  // Returns the file's SHA-256.
  std::string publish();
  // Writes the held samples and closes the file.
  void close();

  const storage::ProfilesMeta& meta() const { return writer_->meta(); }
  std::optional<double> segregation_reference() const { return reference_; }

 private:
  void write_held();

  std::filesystem::path path_;
  std::optional<storage::ProfilesWriter> writer_;
  std::optional<double> reference_;
  std::vector<experiments::TimedProfile> profiles_;
  std::vector<experiments::KineticEnergySample> energies_;
};

// The profiles of a run resumed from checkpoint `ref`. If the log recorded the file's SHA-256
// with that checkpoint, the file must match it and is opened as it is; a missing or
// different file is a storage::ProfilesError (the driver keeps it aside and rebuilds it),
// and HDF5 never sees it. Logs from before hashes were recorded go through
// ProfilesWriter::resume, which drops samples written after the checkpoint.
PublishedProfiles resume_profiles(const std::filesystem::path& path,
                                  const storage::CheckpointRef& ref);

// The SHA-256 of the finished file at `path` (after finalize()).
std::string finished_profiles_sha256(const std::filesystem::path& path);

}  // namespace chute::provenance
