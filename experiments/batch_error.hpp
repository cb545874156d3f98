// The standard error of a time series' mean over a window, by batch means.
//
// Consecutive profile samples (2.5-10 tau apart) are correlated over many samples (the
// index and the layers change over tens to hundreds of tau), so the samples' own scatter over
// sqrt(n) understates the error of their mean by about the root of the correlation length in
// samples. The window's samples are cut into consecutive batches instead (equal numbers of samples:
// equal spans of time, as profiles come at a fixed interval); the batches' means are nearly
// independent once a batch is much longer than that correlation, and their scatter over
// sqrt(batches) is the error. With 5 batches the estimate has 4 degrees of freedom, so it is itself
// uncertain by about a third: an error bar, not a precise number.
#pragma once

#include <cstddef>
#include <vector>

namespace chute::experiments {

// How many batches a run's averaging window is cut into for its mean's error.
inline constexpr std::size_t kWindowBatches = 5;

// The finite y[k] with start < t[k] <= end (the window mean's convention), in order, cut
// into `batches` consecutive runs of n / batches samples (the first n % batches one longer):
// the standard deviation of the batches' means (n - 1 in the denominator) over
// sqrt(batches). NaN when batches < 2, t and y differ in length, or fewer samples than
// batches: no error is better than one from fewer batches than it claims.
double batch_standard_error(const std::vector<double>& t, const std::vector<double>& y,
                            double start, double end, std::size_t batches = kWindowBatches);

}  // namespace chute::experiments
