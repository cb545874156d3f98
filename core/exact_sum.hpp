// A sum of doubles whose result does not depend on the order of its terms: each term is
// rounded once to a multiple of 2^-64 (the quantum) and the multiples are added as 128-bit
// integers, which is exact and associative. A sample summed this way over the particles a
// rank owns and then over the ranks (Comm::sum of 32-bit limbs, also exact) has the same
// bits for any number of ranks, any partition and any memory order; the README's
// "Determinism across ranks" says where Chute uses it (output.summation = "exact").
//
// Resolution and range: a term is kept to 2^-64 ~ 5.4e-20 absolute (a particle's slab
// volume or momentum in units of d and sqrt(g d) loses nothing a profile shows), and its
// magnitude must be below 2^40 ~ 1.1e12; the total must stay below 2^63. A term or total
// out of range, or a NaN, throws std::overflow_error instead of wrapping. Over ranks each
// partial total is checked so; their sum is carried modulo 2^128, exact while the whole
// total is in range, which terms below 2^40 guarantee up to 2^23 of them (a profile's terms,
// slab volumes times velocities of a pile, are below 2^20: up to 2^43 of them).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace chute::core {

class ExactSum {
 public:
  __extension__ using Units = __int128;  // the total in quanta, two's complement
  static constexpr int kQuantumExponent = -64;
  static constexpr double kTermLimit = 1099511627776.0;  // 2^40

  void add(double x) {
    if (!(std::fabs(x) < kTermLimit))
      throw std::overflow_error("ExactSum: term " + std::to_string(x) +
                                " is NaN or beyond 2^40 in magnitude");
    // x = whole + frac exactly (both halves of a double are doubles); frac is scaled to
    // quanta exactly (a power of two) and rounded to the nearest, ties to even.
    const double whole = std::trunc(x);
    const double frac_quanta = std::nearbyint(std::ldexp(x - whole, -kQuantumExponent));
    const Units term = static_cast<Units>(static_cast<std::int64_t>(whole)) * kUnitsPerOne +
                       static_cast<Units>(frac_quanta);
    add_units(term);
  }

  ExactSum& operator+=(const ExactSum& other) {
    add_units(other.units_);
    return *this;
  }

  // The double nearest the exact total (int128 to double rounds to nearest; the scaling
  // by 2^-64 is exact).
  double value() const { return std::ldexp(static_cast<double>(units_), kQuantumExponent); }

  Units units() const { return units_; }
  bool operator==(const ExactSum&) const = default;

  // The total as four 32-bit limbs of its two's-complement bits, least significant first:
  // limbs of several ranks summed as unsigned 64-bit integers (P < 2^32 of them) give the
  // limbs of the sum, which from_limb_sums() carries back into one total.
  using Limbs = std::array<std::uint64_t, 4>;
  Limbs limbs() const {
    __extension__ using U = unsigned __int128;
    const U bits = static_cast<U>(units_);
    Limbs out{};
    for (int k = 0; k < 4; ++k) out[k] = static_cast<std::uint64_t>(bits >> (32 * k)) & 0xffffffffu;
    return out;
  }
  static ExactSum from_limb_sums(const Limbs& sums) {
    __extension__ using U = unsigned __int128;
    U bits = 0;
    for (int k = 0; k < 4; ++k) bits += static_cast<U>(sums[k]) << (32 * k);  // modulo 2^128
    ExactSum s;
    s.units_ = static_cast<Units>(bits);
    return s;
  }

 private:
  static constexpr Units kUnitsPerOne = static_cast<Units>(1) << -kQuantumExponent;

  // 2^127 quanta is 2^63: the total's range.
  void add_units(Units u) {
    if (__builtin_add_overflow(units_, u, &units_))
      throw std::overflow_error("ExactSum: the total is beyond 2^63 in magnitude");
  }

  Units units_ = 0;
};

}  // namespace chute::core
