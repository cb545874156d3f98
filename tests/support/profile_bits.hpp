// Comparing profiles to the bit (a NaN, an empty bin's mean, matches a NaN): how the tests
// say that two ways of sampling give the same profile, never "close enough".
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "experiments/observables.hpp"

namespace chute::test {

inline bool same_bits_or_nan(double x, double y) {
  return (std::isnan(x) && std::isnan(y)) ||
         std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
}

inline bool same_bits_or_nan(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return same_bits_or_nan(x, y);
         });
}

// Every field of the two profiles, grids included.
inline bool same_profile_bits(const experiments::Profile& a, const experiments::Profile& b) {
  bool same = a.grid == b.grid && a.variance_grid == b.variance_grid &&
              same_bits_or_nan(a.clipped_volume, b.clipped_volume);
  for (auto f : {&experiments::Profile::phi, &experiments::Profile::phi_fine,
                 &experiments::Profile::phi_coarse, &experiments::Profile::phi_c,
                 &experiments::Profile::vx, &experiments::Profile::vy, &experiments::Profile::vz,
                 &experiments::Profile::shear_rate, &experiments::Profile::weight_fine,
                 &experiments::Profile::weight_coarse, &experiments::Profile::var_fine,
                 &experiments::Profile::var_coarse})
    same = same && same_bits_or_nan(a.*f, b.*f);
  for (int c = 0; c < 3; ++c)
    same = same && same_bits_or_nan(a.var_fine_xyz[c], b.var_fine_xyz[c]) &&
           same_bits_or_nan(a.var_coarse_xyz[c], b.var_coarse_xyz[c]);
  return same;
}

}  // namespace chute::test
