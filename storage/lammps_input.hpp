// An input script for Debian's LAMMPS (29 Sep 2021, GRANULAR) that integrates the same
// equations as Chute from a data file written by write_lammps_data.
//
// The model's mapping to LAMMPS keywords (the Tsuji damping inversion included) is
// physics and lives in experiments/lammps_model.hpp; this file lays the script out: fix
// freeze for the base, fix nve/sphere, thermo and dump. Every number is written with %.17g
// straight into the command (never through an equal-style variable, which LAMMPS expands
// with only 15 digits).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "experiments/lammps_model.hpp"

namespace chute::storage {

struct LammpsInputOptions {
  std::string data_file = "state.data";
  std::uint64_t steps = 1000;  // `run`, overridable with -var steps N
  std::uint64_t thermo_every = 1000;
  double skin = 0.15;  // neighbor skin, fine diameters
  // A dump of id, type, x, v, omega, f, torque every this many steps (0: none), at full
  // precision and sorted by id, e.g. for comparing with Chute. Overridable with -var.
  std::uint64_t dump_every = 0;
  std::string dump_file = "state.dump";
  // Also write the final state with write_data (no contact history, like every data file).
  std::string final_data;  // empty: none
};

// The script text, and writing it.
std::string lammps_input_text(const experiments::LammpsModel& model,
                              const LammpsInputOptions& options);
void write_lammps_input(const std::filesystem::path& path, const experiments::LammpsModel& model,
                        const LammpsInputOptions& options);

}  // namespace chute::storage
