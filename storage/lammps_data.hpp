// LAMMPS data files (atom_style sphere): a Chute state in and out of LAMMPS.
//
// Columns follow LAMMPS: "Atoms # sphere" lines are `id type diameter density x y z
// [ix iy iz]`, "Velocities" lines are `id vx vy vz wx wy wz` (angular velocity). Numbers
// are written with %.17g and read with strtod, so every double survives the round trip.
//
// Conventions between the two codes:
//   - LAMMPS ids start at 1, Chute ids at 0: LAMMPS id = Chute id + 1. The order of ids,
//     and with it Chute's summation order, is the same on both sides.
//   - mass = density * sphere_mass(d / 2), i.e. density * (pi/6) d^3; Chute's own particles
//     have density 1 and are written as density 1.
//   - x and y are periodic over the header's box; a nonzero xlo/ylo is shifted away so the
//     box is [0, L). z is open: the header's zlo/zhi only have to hold the particles.
//   - Types are mapped to species and frozen flags by a TypeMap. Chute writes 1 fine,
//     2 coarse, 3 fine base (frozen), 4 coarse base (frozen), as the reference inputs do.
//   - Contact history (tangential springs) is not part of a data file: a state read from
//     one starts with every contact fresh, in Chute and in LAMMPS alike.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/state.hpp"
#include "storage/errors.hpp"

namespace chute::storage {

// A data file that cannot be used. The message starts with "file:line: " (or "file: " for
// whole-file problems such as a missing section).
class LammpsDataError : public StorageError {
 public:
  using StorageError::StorageError;
};

// Which LAMMPS atom types are fine, coarse and frozen. Every type in the file must be in
// exactly one of fine_types and coarse_types; frozen_types is a subset of their union.
struct TypeMap {
  std::vector<int> fine_types{1, 3};
  std::vector<int> coarse_types{2, 4};
  std::vector<int> frozen_types{3, 4};

  // Empty if usable, else what is wrong ("type 3 is both fine and coarse").
  std::string validate() const;
};

// The type Chute writes for a particle: 1 fine, 2 coarse, 3 fine base, 4 coarse base.
int lammps_type(core::Species species, bool frozen);
inline constexpr int kLammpsTypeCount = 4;

// The data file text of `state` (particles in id order, box [0, lx) x [0, ly) x the z
// range of the particles with a margin). Histories are not written (see above).
std::string lammps_data_text(const core::State& state, std::string_view title);
// Writes lammps_data_text to `path`; throws StorageError if it cannot.
void write_lammps_data(const std::filesystem::path& path, const core::State& state,
                       std::string_view title);

// Parses a data file's text. `source` names it in messages. The result is canonical
// (sorted by id), at step 0, with zero forces and no contact history; forces must be
// evaluated (Simulation::evaluate_forces) before stepping, as LAMMPS does in its setup.
core::State parse_lammps_data(std::string_view text, const std::string& source,
                              const TypeMap& types);
// Reads and parses `path`; throws LammpsDataError (or StorageError if it cannot be read).
core::State read_lammps_data(const std::filesystem::path& path, const TypeMap& types);

// Ids of the frozen particles, ascending.
std::vector<std::uint64_t> frozen_ids(const core::State& state);

// A run's start from a data file: the state and the SHA-256 of the exact bytes parsed
// (hashing what is parsed, from one read, so the two cannot disagree).
struct LammpsStart {
  core::State state;
  std::string sha256;  // lowercase hex
  std::string text;    // the bytes parsed and hashed
};
// Reads `path` once; if `expected_sha256` is not empty the file must have that SHA-256
// (a manifest that pins its file), else LammpsDataError names both digests.
LammpsStart load_lammps_start(const std::filesystem::path& path, const TypeMap& types,
                              const std::string& expected_sha256 = {});

// A type list as written in a manifest: comma-separated positive integers, e.g. "1,3"
// (spaces allowed, no duplicates, may be empty). Throws std::invalid_argument.
std::vector<int> parse_type_list(std::string_view text);
// The TypeMap of a manifest's [initial] lists (fine_types, coarse_types, frozen_types).
TypeMap type_map(std::string_view fine, std::string_view coarse, std::string_view frozen);

// Where a manifest's initial.lammps_data points: relative paths are relative to the
// folder of the manifest file, as a reader of the manifest expects.
std::filesystem::path resolve_lammps_data_path(const std::filesystem::path& manifest_file,
                                               const std::string& lammps_data);

}  // namespace chute::storage
