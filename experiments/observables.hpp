// The data types of the paper's observables: z-profiles, time series, fits, bursts, g_cc.
//
// Value types only: storage/ writes and reads them (HDF5), and the functions here are
// inline helpers of the types, none doing physics (that is in observables_*.cpp). storage/
// does link chute_experiments (for the LAMMPS model mapping its input script spells out),
// so nothing here relies on being header-only. Units are the project's: length d (mean fine diameter), time
// sqrt(d/g), velocity sqrt(g d), mass rho d^3 (density 1: a fine sphere's mass is pi/6),
// energy rho g d^4 (that mass times g d).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <vector>

#include "core/state.hpp"

namespace chute::experiments {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A uniform grid of z-bins: bin k covers [lower(k), upper(k)). Edges are computed as
// z_min + k * width (never by accumulation) so every user of a grid gets the same bits.
struct ZGrid {
  double z_min = 0.0;
  double width = 0.01;
  std::size_t count = 0;

  double lower(std::size_t k) const { return z_min + static_cast<double>(k) * width; }
  double upper(std::size_t k) const { return z_min + static_cast<double>(k + 1) * width; }
  double centre(std::size_t k) const { return z_min + (static_cast<double>(k) + 0.5) * width; }
  double z_max() const { return lower(count); }
  std::vector<double> centres() const {
    std::vector<double> z(count);
    for (std::size_t k = 0; k < count; ++k) z[k] = centre(k);
    return z;
  }
  std::vector<double> edges() const {
    std::vector<double> z(count + 1);
    for (std::size_t k = 0; k <= count; ++k) z[k] = lower(k);
    return z;
  }
  bool operator==(const ZGrid&) const = default;
};

// What the caller configures: a z range (fixed for a run, so every sample of a (time, z)
// dataset shares one grid) and the two bin widths. The paper uses 0.01 d for phi, phi_c
// and v_x and "a larger bin size" for the velocity variances.
struct ProfileGrid {
  double z_min = 0.0;
  double z_max = 100.0;
  double bin_width = 0.01;
  double variance_bin_width = 0.5;
  // The frozen base is excluded from every profile by default: the paper's profiles
  // describe the flowing pile, and base particles would put a spurious dense layer at z~0.
  bool include_frozen = false;

  // Bins of `width` starting at z_min that cover at least [z_min, z_max]. The small
  // tolerance keeps (100 - 0) / 0.01 = 9999.999... from becoming 10001 bins.
  static ZGrid make(double z_min, double z_max, double width) {
    if (!(width > 0.0) || !(z_max > z_min)) {
      throw std::invalid_argument("ProfileGrid: need bin width > 0 and z_max > z_min");
    }
    const double n = std::ceil((z_max - z_min) / width - 1e-9);
    return ZGrid{z_min, width, static_cast<std::size_t>(n)};
  }
  ZGrid grid() const { return make(z_min, z_max, bin_width); }
  ZGrid variance_grid() const { return make(z_min, z_max, variance_bin_width); }
};

// One profile: an instantaneous sample or a time average.
//
// On `grid` (width bin_width): phi = solid area fraction (exact slab volume of every
// intersected sphere / (bin width * box area)); phi_fine and phi_coarse the same per
// species (phi = phi_fine + phi_coarse up to rounding); phi_c = phi_coarse / phi, the
// coarse share of the solid area, NaN where the bin is empty; vx, vy, vz the
// solid-area-weighted mean velocity, NaN where empty; shear_rate = d vx / dz by central
// differences.
//
// On `variance_grid`: weight_fine / weight_coarse = each species' solid area fraction
// there; var_* = area-weighted mean of |v_i - <v>_s(z)|^2 over species s, about that
// species' own area-weighted bin mean, per component (x, y, z) and summed (the paper's
// <dv^2>), NaN where the species is absent.
struct Profile {
  ZGrid grid;
  ZGrid variance_grid;
  std::vector<double> phi, phi_fine, phi_coarse, phi_c, vx, vy, vz, shear_rate;
  std::vector<double> weight_fine, weight_coarse;
  std::vector<double> var_fine, var_coarse;
  std::array<std::vector<double>, 3> var_fine_xyz, var_coarse_xyz;
  // Solid volume of the counted particles lying outside [z_min, z_max): nonzero means the
  // grid was too short (a swollen pile, airborne particles) or z_min too high.
  double clipped_volume = 0.0;

  // Empty profile of the right sizes (zeros, NaN where a mean is undefined).
  static Profile empty(const ZGrid& g, const ZGrid& vg) {
    Profile p;
    p.grid = g;
    p.variance_grid = vg;
    for (auto* v : {&p.phi, &p.phi_fine, &p.phi_coarse}) v->assign(g.count, 0.0);
    for (auto* v : {&p.phi_c, &p.vx, &p.vy, &p.vz, &p.shear_rate}) v->assign(g.count, kNaN);
    for (auto* v : {&p.weight_fine, &p.weight_coarse}) v->assign(vg.count, 0.0);
    for (auto* v : {&p.var_fine, &p.var_coarse}) v->assign(vg.count, kNaN);
    for (int c = 0; c < 3; ++c) {
      p.var_fine_xyz[c].assign(vg.count, kNaN);
      p.var_coarse_xyz[c].assign(vg.count, kNaN);
    }
    return p;
  }
};

// The segregation observables of one profile sample (paper Eq. 1).
struct SegregationSample {
  double flow_height = kNaN;       // H: upper edge of the highest bin with phi >= 0.35
  double com_fine = kNaN;          // mass-weighted mean z of the mobile fines
  double com_coarse = kNaN;        // ... of the mobile coarse particles
  double index = kNaN;             // 2 (COM_c - COM_f) / H; +1 coarse on top, -1 inverted
  double index_normalized = kNaN;  // index / index at the start of flow
};

struct TimedProfile {
  std::uint64_t step = 0;
  double time = 0.0;
  Profile profile;
  SegregationSample segregation;
};

// Kinetic energy of the mobile particles at one instant (rho g d^4).
struct KineticEnergySample {
  std::uint64_t step = 0;
  double time = 0.0;
  double translational = 0.0;
  double rotational = 0.0;
  double total() const { return translational + rotational; }
};

// An interval where the kinetic energy exceeded factor x its robust baseline.
struct Burst {
  std::uint64_t start_step = 0, peak_step = 0, end_step = 0;
  double start_time = 0.0, peak_time = 0.0, end_time = 0.0;
  double peak_energy = 0.0;
  double baseline_energy = 0.0;  // the running median at the peak
  double flow_height_start = kNaN, flow_height_end = kNaN, flow_height_max = kNaN;
  double delta_flow_height() const { return flow_height_end - flow_height_start; }
};

// Least-squares fit of v_x(z) = A (2/3) sqrt(phi0 g H^3 sin theta) [1 - (1 - z/H)^{3/2}].
struct BagnoldFit {
  double amplitude = kNaN;    // A_Bag, 1/d
  double flow_height = kNaN;  // H used
  double phi0 = 0.581;
  double angle_deg = 22.0;
  double residual_rms = kNaN;  // sqrt(mean squared residual) over the fitted bins
  double r_squared = kNaN;     // 1 - SS_res / SS_tot
  std::size_t points = 0;      // bins used
  std::vector<double> fitted;  // model v_x on the profile grid (NaN outside 0 <= z <= H)
};

// Coarse-coarse radial distribution function (see rdf.hpp for the slab normalization).
struct Rdf {
  std::vector<double> r;             // shell centres, d
  std::vector<double> r_normalized;  // r / ((1 + alpha) d)
  std::vector<double> g;             // pair_count / ideal_count
  std::vector<double> pair_count;    // unordered pairs in each shell
  std::vector<double> ideal_count;   // expected for uniform points in the same slab
  double bin_width = 0.0;
  double alpha = 1.0;
  double slab_thickness = 0.0;  // z extent of the coarse centres
  std::size_t particles = 0;
};

// A least-squares line y = a + slope * t through samples of one series in a window.
struct LinearTrend {
  double slope = kNaN;   // per unit time
  double mean = kNaN;    // mean of y over the samples
  double change = kNaN;  // slope * span / mean: the fitted relative change across the window
  std::size_t samples = 0;
};

// Whether the flow is steady over the averaging window (observables_steady.hpp): the
// fitted relative change of the kinetic energy and of H across the window, each within
// its tolerance. The paper's profiles are averages of steady flows; an average over an
// accelerating or thinning flow is not one, and the summary says so.
struct SteadyState {
  LinearTrend kinetic_energy;
  LinearTrend flow_height;
  double span = kNaN;  // the window's width in time, what `change` is across
  double kinetic_energy_tolerance = kNaN;
  double flow_height_tolerance = kNaN;
  bool steady = false;
};

// The end-of-run products, computed from the stored samples (observables_summary.hpp).
struct RunSummary {
  double window_start_time = 0.0;  // samples with window_start < t <= window_end averaged
  double window_end_time = 0.0;
  std::size_t samples = 0;
  Profile average;
  std::vector<double> phi_c_window;  // rolling mean of average.phi_c
  double rolling_width = 0.0;        // 2 d (1 + alpha)
  double flow_height = kNaN;         // H of average.phi
  BagnoldFit bagnold;
  std::vector<Burst> bursts;
  SteadyState steady;
  std::optional<Rdf> rdf;
};

// Indices of the particles in increasing id order. Every observable sums in this order,
// so its bits do not depend on the engine's memory order (which it re-sorts for locality).
inline std::vector<std::size_t> id_order(const core::Particles& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  return order;
}

}  // namespace chute::experiments
