// The layers' order: how strongly phi_c(z) alternates between coarse-rich and fine-rich
// layers of the paper's wavelength (1 + alpha) d (issue 27). Computed from a profile's
// phi_c(z) and its flow height H alone, so it is known for every run ever recorded,
// including those published before it existed, without re-running them; it is not
// written into profiles.h5, whose bytes a published record's hash fixes.
//
// Global order Lambda: over the bulk 0.15 H < z < 0.85 H (clear of the base's and the
// free surface's own structure), the oscillating part dphi_c = phi_c minus its rolling mean
// over one layer wavelength lambda0 = (1 + alpha) d (so a stacked start's coarse-over-fine
// step, or a segregation gradient, is mostly not counted as layering), times a Hann window
// w(z); then the amplitude of its Fourier mode at wavelength lambda, corrected for what
// the rolling mean takes of that wavelength,
//     A(lambda) = 2 |sum_j w_j dphi_c(z_j) exp(2 pi i z_j / lambda)| / sum_j w_j
//                 / (1 - sinc(pi lambda0 / lambda)),
// maximised over lambda in [0.8, 1.25] (1 + alpha) d (19 values). Units of phi_c: 0 for a
// uniform mixture, 2/pi ~ 0.64 for pure alternating layers with equal thickness, a few
// hundredths for noise; one sharp 0-to-1 step of phi_c in mid-bulk reads as ~0.15. Bins where
// phi_c is undefined (empty) are skipped.
//
// Local order Lambda(z): the same oscillating part demodulated at the global wavelength
// and averaged over one wavelength around each z,
//     Lambda(z) = 2 |mean over |z' - z| < lambda / 2 of dphi_c(z') exp(2 pi i z' / lambda)|,
// so a disruption can be located in height. NaN outside the bulk.
#pragma once

#include <cstddef>
#include <vector>

#include "experiments/observables.hpp"

namespace chute::experiments {

struct LayerOrderOptions {
  double alpha = 2.0;         // the layer wavelength is (1 + alpha) d
  double bulk_low = 0.15;     // the bulk: bulk_low H < z < bulk_high H
  double bulk_high = 0.85;
  double lambda_low = 0.8;    // wavelengths tried: [lambda_low, lambda_high] (1 + alpha) d
  double lambda_high = 1.25;
  std::size_t lambdas = 19;
};

struct LayerOrder {
  double order = kNaN;       // Lambda, units of phi_c
  double wavelength = kNaN;  // the lambda that maximised it, d
  std::vector<double> local;  // Lambda(z) on the profile's grid, NaN outside the bulk
};

// Lambda of phi_c(z) on `grid` with flow height `h`. NaN (and no local profile) where the
// bulk holds fewer than 8 defined bins.
LayerOrder layer_order(const ZGrid& grid, const std::vector<double>& phi_c, double h,
                       const LayerOrderOptions& options);

}  // namespace chute::experiments
