// The paper's contact law (Silbert et al. 2001, model L3), split into its three parts:
//   normal:      linear spring  F_ne = k_n * delta
//   damping:     linear dashpot F_nd = -eta_n * v_n,  eta_n = beta(e) * sqrt(k_n * m_eff)
//   tangential:  linear history spring k_t with optional dashpot, capped at mu * |F_n|
// The evaluation order and the history conventions follow LAMMPS `pair_style granular`
// (hooke / damping tsuji / tangential linear_history), so the two codes integrate the same
// equations; see README "Contact model".
#pragma once

#include <string>

namespace chute::core {

struct ContactParams {
  double k_n = 2.0e5;               // normal stiffness, m g / d
  double restitution = 0.9;         // normal coefficient of restitution e, (0, 1]
  double friction = 0.5;            // Coulomb coefficient mu
  double k_t_ratio = 2.0 / 7.0;     // k_t / k_n
  double tangential_damping = 0.0;  // eta_t / eta_n

  // Empty if valid, else a message naming the offending field and the allowed range.
  std::string validate() const;

  double k_t() const { return k_t_ratio * k_n; }
  // beta(e) = -2 ln e / sqrt(pi^2 + ln^2 e): eta_n = beta * sqrt(k_n m_eff) gives restitution e.
  double damping_factor() const;
};

// Reduced mass of a pair; a frozen partner counts as infinitely heavy.
inline double effective_mass(double m_i, double m_j, bool frozen_i, bool frozen_j) {
  if (frozen_i) return m_j;
  if (frozen_j) return m_i;
  return m_i * m_j / (m_i + m_j);
}

// Duration of a binary collision of reduced mass m_eff: pi / sqrt(k/m - (eta/2m)^2).
double collision_time(const ContactParams& c, double m_eff);

}  // namespace chute::core
