// Runs that start from a LAMMPS data file ([initial] lammps_data) instead of the built pile.
//
// `chute run` reads the file once, pins its SHA-256 into the manifest (so the run id
// changes when the file does) and stores its exact bytes as an object of the run store
// under that same address. From then on the run never looks at the path again: resume,
// reproduce, fork and export take the start from the store, where it cannot change, and a
// bundle carries it to another machine.
#pragma once

#include <filesystem>
#include <string>

#include "core/state.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/object_store.hpp"

namespace chute::provenance {

struct PinnedStart {
  Manifest manifest;  // initial.lammps_data_sha256 filled in
  std::string bytes;  // the data file exactly as read
  core::State state;  // as parsed from `bytes` with the manifest's type map
  double top = 0.0;   // highest point of its particles (z + r)
};

// Reads and parses the data file `manifest` names (relative to `manifest_file`'s folder).
// Throws storage::LammpsDataError naming the file and line for a bad file, or one whose
// SHA-256 differs from a pinned initial.lammps_data_sha256.
PinnedStart pin_lammps_start(const Manifest& manifest, const std::filesystem::path& manifest_file);

// A run records profiles on a z grid set by geometry.resting_height: throws ManifestError
// naming that key and the value needed if the pinned pile is too tall for it.
void require_profiles_cover(const PinnedStart& start, const std::filesystem::path& manifest_file);

// The start state of a data-file run, from the object its pinned SHA-256 addresses. Throws
// storage::NotFoundError if the store lacks it.
core::State lammps_start_state(const storage::ObjectStore& objects, const Manifest& manifest);

// Whether a run starts from a data file.
inline bool starts_from_lammps_data(const Manifest& m) {
  return !m.initial.lammps_data.empty();
}

// Highest top (z + r) of a start whose flow the profile grid of `m` can hold
// (provenance::profile_grid), allowing the flow to dilate by 20 %.
double profile_height_limit(const Manifest& m);

}  // namespace chute::provenance
