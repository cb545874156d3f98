// Coarse-coarse radial distribution function g_cc(r) of a slab periodic in x and y.
//
// Normalization: g(r) = (unordered pairs with separation in the shell) / (the expected
// count for the same number of points placed uniformly at random in the same geometry).
// The geometry is the periodic box area A = lx * ly times the slab [z_lo, z_hi] spanned
// by the counted centres (thickness L); z is not periodic, so pairs near the slab faces
// have fewer partners, and the uniform reference accounts for that exactly:
//   P(|s| < rho) = 4 pi (L rho^3 / 3 - rho^4 / 8) / (A L^2)        for rho <= L,
//                = 5 pi L^2 / (6 A) + pi (rho^2 - L^2) / A           for rho >  L,
// (two uniform points; minimum-image x, y; triangular density of dz), valid while
// rho <= min(lx, ly) / 2, so r_max is capped there. A pile whose coarse particles fill
// only part of the slab (layers) then shows its real structure on top of g = 1.
#pragma once

#include "core/state.hpp"
#include "experiments/observables.hpp"

namespace chute::experiments {

struct RdfOptions {
  // Largest separation. 0: 4 (1 + alpha) d, the range of the paper's Fig. 5b with room to
  // spare (a short range keeps the cell lists effective). Always capped at min(lx, ly)/2.
  double r_max = 0.0;
  double bin_width = 0.05;  // shell width, d
  double alpha = 1.0;       // coarse/fine diameter ratio, for r / ((1 + alpha) d)
  core::Species species = core::Species::coarse;
  bool include_frozen = false;  // the paper counts the coarse particles of the pile
  bool use_cells = true;        // cell lists; false = all pairs (same counts, for tests)
};

// Probability that two independent uniform points of the slab are closer than rho.
double slab_pair_cdf(double rho, double thickness, double area);

Rdf radial_distribution(const core::Particles& particles, const core::Box& box,
                        const RdfOptions& options);

}  // namespace chute::experiments
