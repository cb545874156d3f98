// Sums over the particles each rank owns, reduced over the ranks exactly (core/exact_sum.hpp):
// how a sample of the whole pile is taken without gathering its state onto the leader.
// A function of this kind sees one rank's particles in memory order, owned ones first
// (p[0, owned), ghosts after them, which it must skip), and returns the same number of sums
// on every rank for the same `args`; Simulation::owned_sums adds them over the ranks. Because
// the sums are exact, the result is that of the function over the whole pile on one rank,
// bit for bit, whatever the ranks and the memory order.
//
// The functions are known by name, the same on every rank (one program): core's own below,
// the observables' through experiments::register_sampling_sums(), which the CLI calls on
// every rank before it serves or leads a run.
#pragma once

#include <string>
#include <vector>

#include "core/exact_sum.hpp"
#include "core/state.hpp"

namespace chute::core {

using OwnedSumsFn = std::vector<ExactSum> (*)(const Particles& p, std::size_t owned,
                                              const Box& box, const std::string& args);

// Registers `fn` under `name` (again with the same function: nothing; with another:
// std::logic_error).
void register_owned_sums(const std::string& name, OwnedSumsFn fn);

// The function registered under `name`; std::invalid_argument naming it if there is none.
OwnedSumsFn find_owned_sums(const std::string& name);

// Core's own, registered from the start: the translational and the rotational kinetic
// energy of the mobile particles, (1/2) m |v|^2 and (1/2) (2/5) m r^2 |w|^2 (two sums).
inline constexpr const char* kKineticEnergySums = "core.kinetic_energy";
std::vector<ExactSum> kinetic_energy_sums(const Particles& p, std::size_t owned, const Box& box,
                                          const std::string& args);

}  // namespace chute::core
