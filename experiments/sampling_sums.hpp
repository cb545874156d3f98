// A run's samples from exact sums (output.summation = "exact"): the profile sample (with
// its segregation index) and the kinetic energy, each summed exactly over the particles
// (core/exact_sum.hpp), so that every rank sums the particles it owns and no state is
// gathered for a sample. Their bits are the same for any ranks, threads and memory order,
// and the same from the engine's ranks as from a State of one process (a replay, a
// recomputation); they differ in the last bits from the id-order sums of
// profile_sample and kinetic_energy (experiments/observables_sample.hpp), which every run
// published before this mode keeps.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/exact_sum.hpp"
#include "core/simulation.hpp"
#include "core/state.hpp"
#include "experiments/observables.hpp"
#include "experiments/observables_segregation.hpp"

namespace chute::experiments {

// How a run's samples add their particles' terms (the manifest's output.summation).
enum class Summation { id_order, exact };

// Registers this file's sums with the engine (core/owned_sums.hpp). Every rank of a run
// calls it before the first sample; calling it again does nothing.
void register_sampling_sums();

// Where the sums come from: the engine (each rank its own particles, then an exact sum over
// the ranks) or one State, given a registered sums name and its arguments.
using SumsSource =
    std::function<std::vector<core::ExactSum>(const std::string& name, const std::string& args)>;
SumsSource sums_of(const core::Simulation& sim);
SumsSource sums_of(const core::State& state);

// profile_sample's result, from exact sums: two reductions (the bins' volumes and momenta
// with the centres of mass, then the variances about the first's means).
TimedProfile exact_profile_sample(const SumsSource& sums, const core::Box& box,
                                  const ProfileGrid& grid, SegregationNormalizer& normalizer,
                                  std::uint64_t step, double time);

// kinetic_energy's result, from exact sums (one reduction).
KineticEnergySample exact_kinetic_energy(const SumsSource& sums, std::uint64_t step, double time);

}  // namespace chute::experiments
