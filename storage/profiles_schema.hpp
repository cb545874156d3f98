// The schema of a profile file (storage/profiles_h5.hpp has the layout; internal to
// storage/): its format number, the fields of a sample and of a kinetic-energy record,
// the per-sample columns in the one order in which they are created and written, and the
// root attributes. The columnar writer, the reader and the rewrite all go through these
// tables, so a field added here is written, read and copied everywhere at once.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "experiments/observables.hpp"
#include "storage/profiles_h5.hpp"

namespace chute::storage::h5 {

namespace ex = chute::experiments;

inline constexpr const char* kFormat = "chute-profiles";
// 2: the manifest, code version and parent as root attributes, nominal sample times,
// dimension scales, variable-length strings, the steady-state test. Version 1 files read.
inline constexpr std::uint64_t kFormatVersion = 2;
inline constexpr const char* kEnergyUnit = "rho g d^4";

// A profile array of a sample (on the profile grid or the coarser variance grid).
using VecRef = std::vector<double>& (*)(ex::Profile&);
struct ProfileField {
  const char* name;
  bool on_variance_grid;
  const char* units;
  const char* description;
  VecRef ref;
};
std::span<const ProfileField> profile_fields();

// A number per sample (time, clipped volume, the segregation series).
using ScalarRef = double& (*)(ex::TimedProfile&);
struct ScalarField {
  const char* path;
  const char* units;
  const char* description;
  ScalarRef ref;
};
std::span<const ScalarField> sample_scalars();

// A number per kinetic-energy record after its step.
struct EnergyField {
  const char* name;
  const char* description;
  double (*get)(const ex::KineticEnergySample&);
};
std::span<const EnergyField> energy_fields();

// Columns: every per-sample dataset. Profiles: step, then profile_fields(), then
// sample_scalars(); kinetic energy: step, then energy_fields().
enum class Kind { u64, f64 };
struct Column {
  std::string path;
  Kind kind;
  hsize_t cols;  // 0: one value per sample
  std::string units;
  std::string description;
  std::string z;  // the grid the columns lie on, or empty
};
std::vector<Column> profile_columns(const ex::ZGrid& g, const ex::ZGrid& vg);
std::vector<Column> energy_columns();
hid_t mem_type(Kind k);
hid_t file_type(Kind k);

// Root attributes. read_meta refuses other formats and newer format versions.
void write_meta(hid_t file, const ProfilesMeta& m);
ProfilesMeta read_meta(hid_t file);

}  // namespace chute::storage::h5
