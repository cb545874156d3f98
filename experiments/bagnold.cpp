#include "experiments/bagnold.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace chute::experiments {

double bagnold_scale(double h, const BagnoldOptions& o) {
  const double sin_theta = std::sin(o.angle_deg * std::numbers::pi / 180.0);
  return (2.0 / 3.0) * std::sqrt(o.phi0 * o.gravity * h * h * h * sin_theta);
}

double bagnold_shape(double z, double h) {
  const double depth = std::clamp(1.0 - z / h, 0.0, 1.0);
  return 1.0 - depth * std::sqrt(depth);
}

BagnoldFit fit_bagnold(const std::vector<double>& z, const std::vector<double>& vx, double h,
                       const BagnoldOptions& o) {
  if (z.size() != vx.size()) throw std::invalid_argument("fit_bagnold: z and v_x sizes differ");
  if (!(h > 0.0)) throw std::invalid_argument("fit_bagnold: flow height must be > 0");
  BagnoldFit fit;
  fit.flow_height = h;
  fit.phi0 = o.phi0;
  fit.angle_deg = o.angle_deg;
  const double scale = bagnold_scale(h, o);

  std::vector<std::size_t> used;
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (z[k] >= o.z_min_fit && z[k] <= o.z_max_fraction * h && std::isfinite(vx[k])) {
      used.push_back(k);
    }
  }
  if (used.size() < 2) throw std::invalid_argument("fit_bagnold: fewer than two points to fit");

  // Design matrix of the single basis function; QR rather than normal equations so a
  // later second column (e.g. a basal slip velocity) needs no new numerics.
  const auto m = static_cast<Eigen::Index>(used.size());
  Eigen::MatrixXd basis(m, 1);
  Eigen::VectorXd v(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    basis(i, 0) = scale * bagnold_shape(z[used[i]], h);
    v(i) = vx[used[i]];
  }
  const Eigen::VectorXd a = basis.colPivHouseholderQr().solve(v);
  fit.amplitude = a(0);
  fit.points = used.size();

  const Eigen::VectorXd residual = v - basis * a;
  const double ss_res = residual.squaredNorm();
  const double mean = v.mean();
  const double ss_tot = (v.array() - mean).square().sum();
  fit.residual_rms = std::sqrt(ss_res / static_cast<double>(m));
  fit.r_squared = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : kNaN;

  fit.fitted.assign(z.size(), kNaN);
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (z[k] >= 0.0 && z[k] <= h) fit.fitted[k] = fit.amplitude * scale * bagnold_shape(z[k], h);
  }
  return fit;
}

BagnoldFit fit_bagnold(const Profile& profile, double h, const BagnoldOptions& o) {
  return fit_bagnold(profile.grid.centres(), profile.vx, h, o);
}

}  // namespace chute::experiments
