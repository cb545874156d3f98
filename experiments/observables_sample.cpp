#include "experiments/observables_sample.hpp"

#include "experiments/profiles.hpp"

namespace chute::experiments {

TimedProfile profile_sample(const core::State& state, const ProfileGrid& grid,
                            SegregationNormalizer& normalizer, std::uint64_t step, double time) {
  TimedProfile sample;
  sample.step = step;
  sample.time = time;
  sample.profile = compute_profile(state.particles, state.box, grid);
  sample.segregation =
      normalizer.apply(segregation(state.particles, flow_height(sample.profile)));
  return sample;
}

}  // namespace chute::experiments
