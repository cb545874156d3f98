// Least-squares fit of the Bagnold velocity profile (paper Eq. 2, after Silbert et al.):
//   v_x(z) = A_Bag (2/3) sqrt(phi0 g H^3 sin theta) [1 - (1 - z/H)^{3/2}].
// The model is linear in A_Bag, so the fit is one column of least squares.
#pragma once

#include <vector>

#include "experiments/observables.hpp"

namespace chute::experiments {

struct BagnoldOptions {
  double phi0 = 0.581;      // packing density of the monodisperse reference flow
  double angle_deg = 22.0;  // incline angle theta
  double gravity = 1.0;     // g in the project's units
  // Fit the bins with z_min_fit <= z <= z_max_fraction * H (z = bin centre, measured
  // from the base at z = 0). Defaults: the whole flowing layer, as in the paper.
  double z_min_fit = 0.0;
  double z_max_fraction = 1.0;
};

// (2/3) sqrt(phi0 g H^3 sin theta): the surface speed per unit A_Bag.
double bagnold_scale(double flow_height, const BagnoldOptions& options);
// 1 - (1 - z/H)^{3/2}, clamped to [0, 1] for z outside [0, H].
double bagnold_shape(double z, double flow_height);

// Fits A_Bag to (z, v_x) pairs; non-finite v_x are skipped. Reports the residual RMS and
// R^2 = 1 - SS_res/SS_tot over the fitted points, and the model on the given z.
// Throws std::invalid_argument if H <= 0 or fewer than two points qualify.
BagnoldFit fit_bagnold(const std::vector<double>& z, const std::vector<double>& vx,
                       double flow_height, const BagnoldOptions& options);

// The same on a profile's grid (bin centres, v_x).
BagnoldFit fit_bagnold(const Profile& profile, double flow_height, const BagnoldOptions& options);

}  // namespace chute::experiments
