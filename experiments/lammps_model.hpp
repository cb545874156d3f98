// Chute's model in LAMMPS's terms (Debian's LAMMPS, 29 Sep 2021, GRANULAR).
//
// The model maps one to one: pair_style granular hooke + damping tsuji + tangential
// linear_history, fix wall/gran with the same law for the floor, fix gravity chute, the
// same dt. What needs thought is the damping: LAMMPS takes a Tsuji input c and evaluates a
// polynomial alpha(c) for eta_n = alpha sqrt(m_eff k_n), so Chute's beta(e) has to be
// inverted through that polynomial. That is physics, so it lives here; writing the input
// script is storage's (storage/lammps_input.hpp).
#pragma once

#include <optional>
#include <string>

#include "core/contact_law.hpp"
#include "core/simulation.hpp"

namespace chute::experiments {

// The physics a LAMMPS input must reproduce (what Chute's SimulationParams hold, with the
// chute angle instead of the gravity vector: LAMMPS builds the vector itself).
struct LammpsModel {
  core::ContactParams contact;
  double dt = 5.0e-5;
  double angle_deg = 0.0;        // gravity g (sin theta, 0, -cos theta), |g| = 1
  std::optional<double> wall_z;  // flat floor, or none
};

// The model of an engine configured with `params` on a chute tilted by `angle_deg` (the
// angle its gravity vector was made from).
LammpsModel lammps_model(const core::SimulationParams& params, double angle_deg);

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

// The contact law as LAMMPS keywords, one text for pair_coeff and fix wall/gran so the two
// can never disagree; every number is %.17g. Throws std::invalid_argument for a contact
// law that does not validate or whose damping has no Tsuji input.
struct LammpsContact {
  double beta = 0.0;   // Chute's damping factor beta(e)
  double tsuji = 0.0;  // the Tsuji input for beta (0 when beta is 0: velocity damping)
  std::string keywords;
};
LammpsContact lammps_contact(const core::ContactParams& c);

// %.17g: the shortest printf form that always reads back as the same double.
std::string lammps_number(double v);

}  // namespace chute::experiments
