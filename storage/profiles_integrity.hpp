// Integrity of the HDF5 files a run publishes (profiles.h5, replay slices). libhdf5 is not
// hardened against damaged or hostile files (one flipped byte in an attribute message can
// crash it), so Chute hashes every file it publishes, records the SHA-256 in the event log,
// and checks the file against that record before any HDF5 call opens it.
#pragma once

#include <filesystem>
#include <string>

#include "storage/profiles_h5.hpp"
#include "storage/run_status.hpp"
#include "storage/run_store.hpp"

namespace chute::storage {

// SHA-256 (lowercase hex) of a file's bytes, streamed. NotFoundError if it does not exist.
std::string file_sha256(const std::filesystem::path& path);

// Throws CorruptDataError naming `path` unless it exists with SHA-256 `expected`. An empty
// `expected` (a log written before hashes were recorded) is accepted unchecked.
void verify_file_sha256(const std::filesystem::path& path, const std::string& expected,
                        const std::string& recorded_by);

// A run's profiles.h5 at `path` checked against the SHA-256 its log published last.
void verify_run_profiles(const std::filesystem::path& path, const RunStatus& status);

// read_profiles of a run's profiles.h5, verified first against the run's log.
ProfilesData read_verified_profiles(const RunStore& store, const std::string& run_id,
                                    const ReadOptions& options = {});

}  // namespace chute::storage
