// An input script for Debian's LAMMPS (29 Sep 2021, GRANULAR) that integrates the same
// equations as Chute from a data file written by write_lammps_data.
//
// The model maps one to one: pair_style granular hooke + damping tsuji + tangential
// linear_history, fix wall/gran with the same law for the floor, fix freeze for the base,
// fix gravity chute, fix nve/sphere, the same dt. Every number is written with %.17g
// straight into the command (never through an equal-style variable, which LAMMPS expands
// with only 15 digits).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/contact_law.hpp"

namespace chute::storage {

// The physics the script must reproduce (what Chute's SimulationParams hold, with the
// chute angle instead of the gravity vector: LAMMPS builds the vector itself).
struct LammpsModel {
  core::ContactParams contact;
  double dt = 5.0e-5;
  double angle_deg = 0.0;        // gravity g (sin theta, 0, -cos theta), |g| = 1
  std::optional<double> wall_z;  // flat floor, or none
};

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

// LAMMPS's Tsuji polynomial exactly as pair granular evaluates it (MathSpecial square,
// cube, powint), and as this fix wall/gran evaluates it (std::pow). Both map the input
// value c to the damping ratio alpha, eta_n = alpha sqrt(m_eff k_n).
double tsuji_alpha_pair(double c);
double tsuji_alpha_wall(double c);

// The input value c for which both polynomials return Chute's damping_factor(e) as closely
// as doubles allow: bisection and Newton on the pair polynomial, then a search of the
// neighbouring doubles for the one that minimises the larger of the two errors. The
// polynomial ends by adding two nearly cancelling terms of size up to ~4.5, so its values
// are multiples of their ulp (up to 2^-50): the best c is within 2^-51 = 4.4e-16 of beta
// (exact for e <= 0.7, 1.4e-17 = 1 ulp off at e = 0.9, 4.2e-16 at e = 0.99).
// Throws std::invalid_argument if beta is outside the polynomial's range on [0, 1]
// (restitution below ~0.08).
double tsuji_input(double beta);

// The script text, and writing it.
std::string lammps_input_text(const LammpsModel& model, const LammpsInputOptions& options);
void write_lammps_input(const std::filesystem::path& path, const LammpsModel& model,
                        const LammpsInputOptions& options);

}  // namespace chute::storage
