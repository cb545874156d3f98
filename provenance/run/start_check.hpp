// Checks of a data-file start ([initial] lammps_data) before a run is created from it. A
// LAMMPS file can hold states that Chute's model cannot follow (two atoms at one place, a
// velocity of 1e300, densities of 1e300, diameters that are not in units of d, atoms in
// the floor); each is refused up front with the atom and the rule, instead of ending as a
// "finished" run full of NaN.
#pragma once

#include <filesystem>

#include "core/state.hpp"
#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {

// Largest overlap of two particles of a start, as a fraction of the smaller diameter.
inline constexpr double kMaxStartOverlap = 0.1;
// Densities a start may have: Chute's units take the material density as 1.
inline constexpr double kMinStartDensity = 1.0e-3;
inline constexpr double kMaxStartDensity = 1.0e3;

// Throws ManifestError("<manifest_file>: initial.lammps_data: ...") naming the first
// offending atom (LAMMPS id, id + 1) and what was expected.
void check_start_state(const core::State& state, const Manifest& m,
                       const std::filesystem::path& manifest_file);

}  // namespace chute::provenance
