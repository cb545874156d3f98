// How small a periodic side may be: the one statement of the rule that the manifest check
// (provenance/manifest/validate.cpp) and the LAMMPS data reader (storage/lammps_data.cpp) apply.
#pragma once

namespace chute::core {

// A periodic image must never be a neighbour candidate twice: each periodic side spans at
// least two interaction ranges, the largest contact distance 2 r_max plus a margin of 0.5 d
// over the Verlet skins (core/simulation.hpp).
inline double minimum_periodic_side(double r_max) {
  return 2.0 * (2.0 * r_max + 0.5);
}

// The rule as the error messages spell it.
inline constexpr const char* kMinimumPeriodicSideRule = "2 * (2 r_max + 0.5)";

}  // namespace chute::core
