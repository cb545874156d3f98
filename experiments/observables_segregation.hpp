// Flow height H and the segregation index of paper Eq. (1), as instantaneous values.
#pragma once

#include <optional>

#include "core/state.hpp"
#include "experiments/observables.hpp"

namespace chute::experiments {

// The paper's threshold: H is the highest position with packing density phi >= 0.35.
inline constexpr double kFlowHeightThreshold = 0.35;

// Upper edge of the highest bin with phi >= threshold; NaN if no bin reaches it. We take
// the upper edge (not the centre) so H is the height of the dense material measured from
// the grid origin (the base at z = 0): a pile filling only bin 0 has H = one bin width.
// The choice moves H by half a bin (0.005 d at the paper's bins).
double flow_height(const Profile& profile, double threshold = kFlowHeightThreshold);

// Mass-weighted mean z of the mobile fines and of the mobile coarse particles (the frozen
// base is never counted) and index = 2 (COM_c - COM_f) / H. Sign convention (paper): +1
// for complete usual segregation, coarse above fines; -1 for complete reverse
// segregation. For a continuous fine block [0, h] under a coarse block [h, H] the COMs
// are h/2 and (h + H)/2, so the index is exactly +1 whatever f_c. NaN if a species has no
// mobile particle or H is not positive. index_normalized is left NaN (see below).
SegregationSample segregation(const core::Particles& particles, double flow_height);

// Normalizes the index by its value at the start of flow (the paper plots it "normalized
// to unity at t = 0"). The first sample seen sets the reference, unless one was restored:
// on resume, set `reference` to the first stored raw index so the normalized series
// continues unchanged. A zero or NaN reference gives NaN.
struct SegregationNormalizer {
  std::optional<double> reference;
  SegregationSample apply(SegregationSample s);
};

}  // namespace chute::experiments
