#include "experiments/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace chute::experiments {

double sphere_slab_volume(double r, double a, double b) {
  a = std::max(a, -r);
  b = std::min(b, r);
  if (!(b > a)) return 0.0;
  return std::numbers::pi * (b - a) * (r * r - (a * a + a * b + b * b) / 3.0);
}

namespace {

// Calls fn(k, volume) for every bin k of g that the sphere (centre z, radius r) meets.
// The index range is widened by one bin on each side so floor() rounding can never drop
// a sliver; the empty extra slabs are skipped. Adjacent slabs share their edge value
// (upper(k) == lower(k + 1) bitwise), so the pieces tile the sphere exactly.
template <class Fn>
void for_each_slab(const ZGrid& g, double z, double r, Fn&& fn) {
  if (g.count == 0) return;
  const double lo = (z - r - g.z_min) / g.width;
  const double hi = (z + r - g.z_min) / g.width;
  const double n = static_cast<double>(g.count);
  if (hi < -1.0 || lo > n) return;
  const auto first = static_cast<std::size_t>(std::max(0.0, std::floor(lo) - 1.0));
  const auto last = static_cast<std::size_t>(std::min(n - 1.0, std::floor(hi) + 1.0));
  for (std::size_t k = first; k <= last; ++k) {
    const double v = sphere_slab_volume(r, g.lower(k) - z, g.upper(k) - z);
    if (v > 0.0) fn(k, v);
  }
}

// Solid volume of the sphere outside [z_min, z_max) of the grid.
double outside_volume(const ZGrid& g, double z, double r) {
  return sphere_slab_volume(r, -r, g.z_min - z) + sphere_slab_volume(r, g.z_max() - z, r);
}

bool counted(const core::Particles& p, std::size_t i, const ProfileGrid& grid) {
  return grid.include_frozen || p.frozen[i] == 0;
}

// Fills the variance grid: species weights, then variances about each species' bin mean.
// Two passes over the particles (means first) rather than <v^2> - <v>^2, because the flow
// speed (tens of sqrt(gd)) is far larger than the fluctuations we are after.
void fill_variances(const core::Particles& p, const std::vector<std::size_t>& order,
                    const ProfileGrid& grid, double norm, Profile& out) {
  const ZGrid& vg = out.variance_grid;
  const std::size_t n = vg.count;
  std::array<std::vector<double>, 2> vol{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::array<std::vector<core::Vec3>, 2> mom{std::vector<core::Vec3>(n, core::Vec3::Zero()),
                                             std::vector<core::Vec3>(n, core::Vec3::Zero())};
  for (std::size_t i : order) {
    if (!counted(p, i, grid)) continue;
    const int s = p.species[i] == core::Species::coarse ? 1 : 0;
    const core::Vec3& v = p.velocity[i];
    for_each_slab(vg, p.position[i].z(), p.radius[i], [&](std::size_t k, double w) {
      vol[s][k] += w;
      mom[s][k] += w * v;
    });
  }
  std::array<std::vector<core::Vec3>, 2> mean;
  for (int s = 0; s < 2; ++s) {
    mean[s].assign(n, core::Vec3::Zero());
    for (std::size_t k = 0; k < n; ++k) {
      if (vol[s][k] > 0.0) mean[s][k] = mom[s][k] / vol[s][k];
    }
  }
  std::array<std::vector<core::Vec3>, 2> sq{std::vector<core::Vec3>(n, core::Vec3::Zero()),
                                            std::vector<core::Vec3>(n, core::Vec3::Zero())};
  for (std::size_t i : order) {
    if (!counted(p, i, grid)) continue;
    const int s = p.species[i] == core::Species::coarse ? 1 : 0;
    const core::Vec3& v = p.velocity[i];
    for_each_slab(vg, p.position[i].z(), p.radius[i], [&](std::size_t k, double w) {
      const core::Vec3 dv = v - mean[s][k];
      sq[s][k] += w * dv.cwiseProduct(dv);
    });
  }
  for (std::size_t k = 0; k < n; ++k) {
    out.weight_fine[k] = vol[0][k] / norm;
    out.weight_coarse[k] = vol[1][k] / norm;
    for (int s = 0; s < 2; ++s) {
      if (!(vol[s][k] > 0.0)) continue;
      const core::Vec3 var = sq[s][k] / vol[s][k];
      auto& xyz = s == 0 ? out.var_fine_xyz : out.var_coarse_xyz;
      auto& total = s == 0 ? out.var_fine : out.var_coarse;
      for (int c = 0; c < 3; ++c) xyz[c][k] = var[c];
      total[k] = var.x() + var.y() + var.z();
    }
  }
}

}  // namespace

Profile compute_profile(const core::Particles& p, const core::Box& box, const ProfileGrid& grid) {
  Profile out = Profile::empty(grid.grid(), grid.variance_grid());
  const ZGrid& g = out.grid;
  const std::size_t n = g.count;
  const double area = box.lx * box.ly;
  if (!(area > 0.0)) throw std::invalid_argument("compute_profile: box area must be > 0");

  const std::vector<std::size_t> order = id_order(p);
  std::vector<double> vol_f(n, 0.0), vol_c(n, 0.0);
  std::vector<core::Vec3> mom(n, core::Vec3::Zero());
  for (std::size_t i : order) {
    if (!counted(p, i, grid)) continue;
    const bool coarse = p.species[i] == core::Species::coarse;
    const double z = p.position[i].z();
    const double r = p.radius[i];
    const core::Vec3& v = p.velocity[i];
    out.clipped_volume += outside_volume(g, z, r);
    for_each_slab(g, z, r, [&](std::size_t k, double w) {
      (coarse ? vol_c : vol_f)[k] += w;
      mom[k] += w * v;
    });
  }

  const double norm = g.width * area;
  for (std::size_t k = 0; k < n; ++k) {
    const double vol = vol_f[k] + vol_c[k];
    out.phi_fine[k] = vol_f[k] / norm;
    out.phi_coarse[k] = vol_c[k] / norm;
    out.phi[k] = vol / norm;
    if (vol > 0.0) {
      out.phi_c[k] = vol_c[k] / vol;
      out.vx[k] = mom[k].x() / vol;
      out.vy[k] = mom[k].y() / vol;
      out.vz[k] = mom[k].z() / vol;
    }
  }
  out.shear_rate = central_difference(out.vx, g.width);
  fill_variances(p, order, grid, out.variance_grid.width * area, out);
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
