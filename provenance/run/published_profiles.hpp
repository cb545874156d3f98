// The run driver's profiles.h5 writer. Samples are held in memory between checkpoints. A
// checkpoint publishes them in two steps around its log records: publish() writes them into
// a staged copy of the file and returns the copy's SHA-256 (recorded in Checkpointed), and
// commit() renames the copy over profiles.h5 once the record is durable. So at any moment
// profiles.h5 is exactly a file the log names, and a kill anywhere leaves either that file
// or, between record and rename, the staged copy with the newly recorded hash: a resume can
// verify the file byte for byte before any HDF5 call, and a file that matches nothing the
// log recorded is damage, not a run killed between or inside checkpoints.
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
  // `writer` is open on the file at `path` (just created, opened or resumed); it is closed
  // here, after its meta and normalization reference are taken.
  PublishedProfiles(std::filesystem::path path, storage::ProfilesWriter writer);

  // Held until publish() or stage().
  void append_profile(const experiments::TimedProfile& sample);
  void append_kinetic_energy(const experiments::KineticEnergySample& sample);

  // Copies profiles.h5 to the staging name, appends the held samples there and returns the
  // staged file's SHA-256. profiles.h5 itself is unchanged until commit().
  std::string publish();
  // Renames the staged file over profiles.h5 (durably).
  void commit();
  // publish() without hashing, for the end of a run: returns the staged file's path, for
  // the summary to be written into it before commit().
  std::filesystem::path stage();
  // Removes the staged copy: for a failure (a full disk) before any record names its hash,
  // so that nothing half-written stays behind. stage() does it for its own failures.
  void discard_staged();
  // Samples still held are published and committed (an early stop holds none: its last
  // step is a checkpoint).
  void close();

  const storage::ProfilesMeta& meta() const { return meta_; }
  std::optional<double> segregation_reference() const { return reference_; }

  // The staging name beside `path` (a storage temporary name, which no reader takes as a
  // run file).
  static std::filesystem::path staged_path(const std::filesystem::path& path);

 private:
  std::filesystem::path path_;
  storage::ProfilesMeta meta_;
  std::optional<double> reference_;
  std::vector<experiments::TimedProfile> profiles_;
  std::vector<experiments::KineticEnergySample> energies_;
};

// The profiles of a run resumed from checkpoint `ref` of `status`. With hashes in the log,
// profiles.h5 must be the file recorded with that checkpoint (opened as it is), or the
// staged copy a kill left between the record and its rename (renamed into place first), or
// the finished file the log published after it (a kill in finish(): its summary is dropped).
// Anything else is a storage::ProfilesError: the driver keeps it aside and rebuilds it, and
// HDF5 never sees it. Logs from before hashes were recorded go through
// ProfilesWriter::resume, which drops samples written after the checkpoint.
PublishedProfiles resume_profiles(const std::filesystem::path& path,
                                  const storage::CheckpointRef& ref,
                                  const storage::RunStatus& status);

}  // namespace chute::provenance
