// The profile sample a run records at one step: the z-binned profile of the state, its flow
// height, and the segregation index normalized to the run's first sample. One function, so
// a run, its replayed slices and its recomputed profiles give the same bits for one state.
#pragma once

#include <cstdint>

#include "core/state.hpp"
#include "experiments/observables.hpp"
#include "experiments/observables_segregation.hpp"

namespace chute::experiments {

// `state` in canonical (id) order, so the bits do not depend on the engine's memory order;
// `time` is the sample's nominal time label. The first sample a normalizer sees sets its
// reference.
TimedProfile profile_sample(const core::State& state, const ProfileGrid& grid,
                            SegregationNormalizer& normalizer, std::uint64_t step, double time);

}  // namespace chute::experiments
