// The sums a profile sample is made of, per z-bin, and the one way they become a Profile.
// Two kinds of running sum fill them: doubles added in id order (compute_profile,
// segregation: today's bits, which every published record holds) and exact sums
// (core/exact_sum.hpp) added in any order, over the particles of each rank
// (experiments/sampling_sums.hpp, output.summation = "exact"). Both run the same loops
// below and finish through the same functions, so the two differ only in how the terms
// are added.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/exact_sum.hpp"
#include "core/state.hpp"
#include "experiments/observables.hpp"
#include "experiments/profiles.hpp"

namespace chute::experiments::bins {

inline void add_to(double& sum, double x) {
  sum += x;
}
inline void add_to(core::ExactSum& sum, double x) {
  sum.add(x);
}
inline double value_of(double sum) {
  return sum;
}
inline double value_of(const core::ExactSum& sum) {
  return sum.value();
}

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
inline double outside_volume(const ZGrid& g, double z, double r) {
  return sphere_slab_volume(r, -r, g.z_min - z) + sphere_slab_volume(r, g.z_max() - z, r);
}

inline bool counted(const core::Particles& p, std::size_t i, const ProfileGrid& grid) {
  return grid.include_frozen || p.frozen[i] == 0;
}

inline int species_slot(const core::Particles& p, std::size_t i) {
  return p.species[i] == core::Species::coarse ? 1 : 0;
}

template <class S>
using Vec3Sum = std::array<S, 3>;

template <class S>
void add_to(Vec3Sum<S>& sum, double w, const core::Vec3& v) {
  for (int c = 0; c < 3; ++c) add_to(sum[c], w * v[c]);
}

// Per bin of the profile grid: solid volume of each species and volume-weighted velocity;
// on the variance grid, the same per species (the first pass of the variances).
template <class S>
struct ProfileBins {
  std::vector<S> volume_fine, volume_coarse;
  std::vector<Vec3Sum<S>> momentum;
  S clipped_volume{};
  std::array<std::vector<S>, 2> variance_volume;
  std::array<std::vector<Vec3Sum<S>>, 2> variance_momentum;

  ProfileBins(std::size_t n, std::size_t nv)
      : volume_fine(n), volume_coarse(n), momentum(n), variance_volume{std::vector<S>(nv), std::vector<S>(nv)},
        variance_momentum{std::vector<Vec3Sum<S>>(nv), std::vector<Vec3Sum<S>>(nv)} {}

  void add(const core::Particles& p, std::size_t i, const ProfileGrid& grid, const ZGrid& g,
           const ZGrid& vg) {
    if (!counted(p, i, grid)) return;
    const bool coarse = p.species[i] == core::Species::coarse;
    const double z = p.position[i].z();
    const double r = p.radius[i];
    const core::Vec3& v = p.velocity[i];
    add_to(clipped_volume, outside_volume(g, z, r));
    for_each_slab(g, z, r, [&](std::size_t k, double w) {
      add_to((coarse ? volume_coarse : volume_fine)[k], w);
      add_to(momentum[k], w, v);
    });
    const int s = species_slot(p, i);
    for_each_slab(vg, z, r, [&](std::size_t k, double w) {
      add_to(variance_volume[s][k], w);
      add_to(variance_momentum[s][k], w, v);
    });
  }
};

// Per species and variance bin, the mean velocity the second pass subtracts.
using VarianceMeans = std::array<std::vector<core::Vec3>, 2>;

// The second pass: per species and variance bin, the volume-weighted squared deviation
// from that species' bin mean, per component. Two passes rather than <v^2> - <v>^2,
// because the flow speed (tens of sqrt(gd)) is far larger than the fluctuations.
template <class S>
struct VarianceSquares {
  std::array<std::vector<Vec3Sum<S>>, 2> squares;

  explicit VarianceSquares(std::size_t nv)
      : squares{std::vector<Vec3Sum<S>>(nv), std::vector<Vec3Sum<S>>(nv)} {}

  void add(const core::Particles& p, std::size_t i, const ProfileGrid& grid, const ZGrid& vg,
           const VarianceMeans& mean) {
    if (!counted(p, i, grid)) return;
    const int s = species_slot(p, i);
    const core::Vec3& v = p.velocity[i];
    for_each_slab(vg, p.position[i].z(), p.radius[i], [&](std::size_t k, double w) {
      const core::Vec3 dv = v - mean[s][k];
      add_to(squares[s][k], w, dv.cwiseProduct(dv));
    });
  }
};

// Mass and mass-weighted height of the mobile fines [0] and coarse particles [1]: the
// centres of mass of the segregation index (paper Eq. 1).
template <class S>
struct SegregationSums {
  std::array<S, 2> mass{}, mass_z{};

  void add(const core::Particles& p, std::size_t i) {
    if (p.frozen[i] != 0) return;
    const int s = species_slot(p, i);
    add_to(mass[s], p.mass[i]);
    add_to(mass_z[s], p.mass[i] * p.position[i].z());
  }
};

// The sums as doubles, the finishing functions' input.
struct ProfileTotals {
  std::vector<double> volume_fine, volume_coarse;
  std::vector<core::Vec3> momentum;
  double clipped_volume = 0.0;
  std::array<std::vector<double>, 2> variance_volume;
  std::array<std::vector<core::Vec3>, 2> variance_momentum;
};

template <class S>
core::Vec3 value_of(const Vec3Sum<S>& s) {
  return core::Vec3(value_of(s[0]), value_of(s[1]), value_of(s[2]));
}

template <class S>
std::vector<core::Vec3> values_of(const std::vector<Vec3Sum<S>>& s) {
  std::vector<core::Vec3> out(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) out[k] = value_of(s[k]);
  return out;
}

template <class S>
std::vector<double> values_of(const std::vector<S>& s) {
  std::vector<double> out(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) out[k] = value_of(s[k]);
  return out;
}

template <class S>
ProfileTotals totals_of(const ProfileBins<S>& b) {
  ProfileTotals t;
  t.volume_fine = values_of(b.volume_fine);
  t.volume_coarse = values_of(b.volume_coarse);
  t.momentum = values_of(b.momentum);
  t.clipped_volume = value_of(b.clipped_volume);
  for (int s = 0; s < 2; ++s) {
    t.variance_volume[s] = values_of(b.variance_volume[s]);
    t.variance_momentum[s] = values_of(b.variance_momentum[s]);
  }
  return t;
}

// Each species' bin mean velocity (zero where it is absent).
VarianceMeans variance_means(const ProfileTotals& t);

// phi, phi_c, v, the shear rate and the variances from the sums; `area` = lx * ly.
// `squares` per species and variance bin, from VarianceSquares.
void finish_profile(const ProfileTotals& t, const std::array<std::vector<core::Vec3>, 2>& squares,
                    double area, Profile& out);

// The centres of mass and the index at flow height h.
SegregationSample finish_segregation(const std::array<double, 2>& mass,
                                     const std::array<double, 2>& mass_z, double h);

}  // namespace chute::experiments::bins
