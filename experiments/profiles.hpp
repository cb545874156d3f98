// Area-weighted z-profiles of the pile (paper, Methods): phi, phi_c, v and the per-species
// velocity variances, plus the derived shear rate and rolling mean.
//
// Binning choice: the paper weights each intersected particle by its cross-section
// pi (r^2 - (z - z_i)^2) in the horizontal plane. Instead of sampling that at the bin
// centre we integrate it over the bin exactly, i.e. each sphere contributes the volume of
// its slab within [z_k, z_k+1), divided by (bin width x box area). The sum over bins of a
// sphere is then exactly its volume, and thin bins near a sphere's poles are not biased.
// Velocities are weighted by the same slab volumes.
#pragma once

#include <vector>

#include "core/state.hpp"
#include "experiments/observables.hpp"

namespace chute::experiments {

// Volume of the part of a sphere of radius r (centred at 0) with a <= z <= b; a and b
// are clipped to [-r, r]. Written as pi (b - a) (r^2 - (a^2 + a b + b^2) / 3) so the
// difference of cubes never cancels.
double sphere_slab_volume(double r, double a, double b);

// The profile of one configuration. Counts mobile particles only unless
// grid.include_frozen; sums in id order, so the result does not depend on memory order.
// Periodic in x and y: the box area lx * ly normalizes phi.
Profile compute_profile(const core::Particles& particles, const core::Box& box,
                        const ProfileGrid& grid);

// d f / dz on a uniform grid of spacing h: central differences wherever both neighbours
// are finite (a single empty bin is bridged), one-sided where one neighbour is missing
// (the ends, next to an empty region), NaN where the bin itself and one side are missing.
std::vector<double> central_difference(const std::vector<double>& f, double h);

// Plain rolling mean of f over the bins whose centres lie within +- window/2 of each
// bin's centre (the paper's window-averaged phi_c uses window = 2 d (1 + alpha)). NaN
// entries are skipped; near the ends the window holds fewer bins; a NaN centre stays NaN
// so the mean is never extended above the free surface.
std::vector<double> rolling_mean(const std::vector<double>& f, const ZGrid& grid, double window);

}  // namespace chute::experiments
