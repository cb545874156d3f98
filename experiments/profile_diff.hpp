// Comparing two time-averaged profiles field by field (`chute diff`), on z and on z/H.
//
// On z the second profile is compared with the first at the first's bin centres (bin by
// bin when the grids are equal, else linearly interpolated); on z/H both are sampled at
// the same scaled heights zeta = (j + 1/2) / N, j < N, each at z = zeta H of its own H,
// which lines up piles that swelled differently. Only points where both values are defined
// count. "L2" is the root mean square of the difference over those points, "max" its
// largest magnitude; a profile compared with itself gives exactly 0 for both.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/observables.hpp"

namespace chute::experiments {

// The comparable fields: phi, phi_fine, phi_coarse, phi_c, vx, vy, vz, shear_rate (on the
// profile grid) and weight_fine, weight_coarse, var_fine, var_coarse (on the variance
// grid).
const std::vector<std::string>& profile_field_names();

// The values of `field` and the grid they are on. std::invalid_argument naming the field
// and listing the known ones for an unknown name.
const std::vector<double>& profile_field(const Profile& p, std::string_view field);
const ZGrid& profile_field_grid(const Profile& p, std::string_view field);

// Linear interpolation of bin-centre values at z: the value itself at a centre, NaN
// outside [first centre, last centre] or where a bracketing value is NaN.
double sample_at(const ZGrid& grid, const std::vector<double>& values, double z);

struct AlignedCurves {
  std::vector<double> x;     // z, or z/H
  std::vector<double> a, b;  // both defined at every x
};

struct FieldDifference {
  std::string field;
  AlignedCurves on_z, on_scaled;
  double l2_z = kNaN, max_z = kNaN;            // NaN when no point is shared
  double l2_scaled = kNaN, max_scaled = kNaN;  // NaN also when an H is undefined
};

FieldDifference diff_field(const Profile& a, double flow_height_a, const Profile& b,
                           double flow_height_b, std::string_view field,
                           std::size_t scaled_points = 200);

}  // namespace chute::experiments
