// The paper's contact law (Silbert et al. 2001, model L3), split into its three parts:
//   normal:      linear spring  F_ne = k_n * delta
//   damping:     linear dashpot F_nd = -eta_n * v_n,  eta_n = beta(e) * sqrt(k_n * m_eff)
//   tangential:  linear history spring k_t with optional dashpot, capped at mu * |F_n|
// The evaluation order and the history conventions follow LAMMPS `pair_style granular`
// (hooke / damping tsuji / tangential linear_history), so the two codes integrate the same
// equations; see README "Contact model".
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>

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

// The allowed range of each parameter, stated once: ContactParams::validate and the
// manifest's contact.* keys (provenance/manifest/keys.cpp) both read this table, so an
// engine built from code and one built from a manifest refuse the same values. Every range
// excludes NaN and infinities (each comparison is false for NaN; inf fails the upper bound).
namespace contact_range {
inline constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool positive(double v) { return v > 0.0 && v < kInf; }
constexpr bool restitution(double v) { return v > 0.0 && v <= 1.0; }
constexpr bool non_negative(double v) { return v >= 0.0 && v < kInf; }
}  // namespace contact_range

struct ContactParamRule {
  std::string_view name;        // the field's name: "k_n" (its manifest key: "contact.k_n")
  double ContactParams::*field;
  bool (*allowed)(double);
  std::string_view expected;    // "a float > 0": completes "must be ..." and "expected ..."
};

inline constexpr std::array<ContactParamRule, 5> kContactParamRules{{
    {"k_n", &ContactParams::k_n, contact_range::positive, "a float > 0"},
    {"restitution", &ContactParams::restitution, contact_range::restitution, "a float in (0, 1]"},
    {"friction", &ContactParams::friction, contact_range::non_negative, "a float >= 0"},
    {"k_t_ratio", &ContactParams::k_t_ratio, contact_range::non_negative, "a float >= 0"},
    {"tangential_damping", &ContactParams::tangential_damping, contact_range::non_negative,
     "a float >= 0"},
}};

// Reduced mass of a pair; a frozen partner counts as infinitely heavy.
inline double effective_mass(double m_i, double m_j, bool frozen_i, bool frozen_j) {
  if (frozen_i) return m_j;
  if (frozen_j) return m_i;
  return m_i * m_j / (m_i + m_j);
}

// Duration of a binary collision of reduced mass m_eff: pi / sqrt(k/m - (eta/2m)^2).
double collision_time(const ContactParams& c, double m_eff);

}  // namespace chute::core
