#include "experiments/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "experiments/profile_bins.hpp"

namespace chute::experiments {

double sphere_slab_volume(double r, double a, double b) {
  a = std::max(a, -r);
  b = std::min(b, r);
  if (!(b > a)) return 0.0;
  return std::numbers::pi * (b - a) * (r * r - (a * a + a * b + b * b) / 3.0);
}

namespace bins {

VarianceMeans variance_means(const ProfileTotals& t) {
  VarianceMeans mean;
  for (int s = 0; s < 2; ++s) {
    const std::size_t n = t.variance_volume[s].size();
    mean[s].assign(n, core::Vec3::Zero());
    for (std::size_t k = 0; k < n; ++k) {
      if (t.variance_volume[s][k] > 0.0) mean[s][k] = t.variance_momentum[s][k] / t.variance_volume[s][k];
    }
  }
  return mean;
}

void finish_profile(const ProfileTotals& t, const std::array<std::vector<core::Vec3>, 2>& squares,
                    double area, Profile& out) {
  const ZGrid& g = out.grid;
  const double norm = g.width * area;
  out.clipped_volume = t.clipped_volume;
  for (std::size_t k = 0; k < g.count; ++k) {
    const double vol = t.volume_fine[k] + t.volume_coarse[k];
    out.phi_fine[k] = t.volume_fine[k] / norm;
    out.phi_coarse[k] = t.volume_coarse[k] / norm;
    out.phi[k] = vol / norm;
    if (vol > 0.0) {
      out.phi_c[k] = t.volume_coarse[k] / vol;
      out.vx[k] = t.momentum[k].x() / vol;
      out.vy[k] = t.momentum[k].y() / vol;
      out.vz[k] = t.momentum[k].z() / vol;
    }
  }
  out.shear_rate = central_difference(out.vx, g.width);
  const double variance_norm = out.variance_grid.width * area;
  for (std::size_t k = 0; k < out.variance_grid.count; ++k) {
    out.weight_fine[k] = t.variance_volume[0][k] / variance_norm;
    out.weight_coarse[k] = t.variance_volume[1][k] / variance_norm;
    for (int s = 0; s < 2; ++s) {
      if (!(t.variance_volume[s][k] > 0.0)) continue;
      const core::Vec3 var = squares[s][k] / t.variance_volume[s][k];
      auto& xyz = s == 0 ? out.var_fine_xyz : out.var_coarse_xyz;
      auto& total = s == 0 ? out.var_fine : out.var_coarse;
      for (int c = 0; c < 3; ++c) xyz[c][k] = var[c];
      total[k] = var.x() + var.y() + var.z();
    }
  }
}

SegregationSample finish_segregation(const std::array<double, 2>& mass,
                                     const std::array<double, 2>& mass_z, double h) {
  SegregationSample out;
  out.flow_height = h;
  if (mass[0] > 0.0) out.com_fine = mass_z[0] / mass[0];
  if (mass[1] > 0.0) out.com_coarse = mass_z[1] / mass[1];
  if (h > 0.0) out.index = 2.0 * (out.com_coarse - out.com_fine) / h;
  return out;
}

}  // namespace bins

Profile compute_profile(const core::Particles& p, const core::Box& box, const ProfileGrid& grid) {
  Profile out = Profile::empty(grid.grid(), grid.variance_grid());
  const double area = box.lx * box.ly;
  if (!(area > 0.0)) throw std::invalid_argument("compute_profile: box area must be > 0");
  const std::vector<std::size_t> order = id_order(p);
  bins::ProfileBins<double> sums(out.grid.count, out.variance_grid.count);
  for (std::size_t i : order) sums.add(p, i, grid, out.grid, out.variance_grid);
  const bins::ProfileTotals totals = bins::totals_of(sums);
  const bins::VarianceMeans mean = bins::variance_means(totals);
  bins::VarianceSquares<double> squares(out.variance_grid.count);
  for (std::size_t i : order) squares.add(p, i, grid, out.variance_grid, mean);
  bins::finish_profile(totals, {bins::values_of(squares.squares[0]), bins::values_of(squares.squares[1])},
                       area, out);
  return out;
}

std::vector<double> central_difference(const std::vector<double>& f, double h) {
  const std::size_t n = f.size();
  std::vector<double> d(n, kNaN);
  auto ok = [&](std::size_t k) { return std::isfinite(f[k]); };
  for (std::size_t k = 0; k < n; ++k) {
    const bool left = k > 0 && ok(k - 1);
    const bool right = k + 1 < n && ok(k + 1);
    if (left && right) {
      d[k] = (f[k + 1] - f[k - 1]) / (2.0 * h);
    } else if (right && ok(k)) {
      d[k] = (f[k + 1] - f[k]) / h;
    } else if (left && ok(k)) {
      d[k] = (f[k] - f[k - 1]) / h;
    }
  }
  return d;
}

std::vector<double> rolling_mean(const std::vector<double>& f, const ZGrid& grid, double window) {
  const std::size_t n = f.size();
  // Bins j with |j - k| * width <= window / 2; the tolerance keeps an exact half-window
  // (e.g. 0.5 / 0.01 = 49.99999...) from losing its outermost bins.
  const auto half = static_cast<std::size_t>(std::floor(0.5 * window / grid.width + 1e-9));
  std::vector<double> out(n, kNaN);
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(f[k])) continue;
    const std::size_t lo = k >= half ? k - half : 0;
    const std::size_t hi = std::min(n - 1, k + half);
    double sum = 0.0;
    std::size_t m = 0;
    for (std::size_t j = lo; j <= hi; ++j) {
      if (std::isfinite(f[j])) {
        sum += f[j];
        ++m;
      }
    }
    out[k] = sum / static_cast<double>(m);
  }
  return out;
}

}  // namespace chute::experiments
