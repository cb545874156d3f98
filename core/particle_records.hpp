// The messages of a domain-decomposed run: particles (moving to a new owner, or copied as
// ghosts), the contact histories that travel with them, whole states and parameters.
// Every value travels as its exact bytes (core/byte_pack.hpp).
#pragma once

#include <string>
#include <vector>

#include "core/byte_pack.hpp"
#include "core/simulation.hpp"
#include "core/state.hpp"

namespace chute::core {

// What a record of particle k carries (core/particle_fields.hpp, codec::ghost_record and
// codec::migrant): a ghost needs what the pair kernel reads (id, species, frozen, radius,
// mass, position, velocity, angular velocity); a particle changing owner needs all of its
// state (force, torque, image counters too).
enum class Record { ghost, owned };

void pack_particle(BytePacker& out, const Particles& p, std::size_t k, Record what);
// Appends the particle read to p (a ghost with zero force, torque and images).
void unpack_particle(ByteReader& in, Particles& p, Record what);

// The histories keyed by particle `id`: its pair springs with id as the lower id (pairs
// sorted by id pair) and its wall spring (walls sorted by id).
void pack_histories(BytePacker& out, std::uint64_t id, const std::vector<PairHistory>& pairs,
                    const std::vector<WallHistory>& walls);
void unpack_histories(ByteReader& in, std::vector<PairHistory>& pairs,
                      std::vector<WallHistory>& walls);

std::string pack_state(const State& s);
State unpack_state(const std::string& bytes);

std::string pack_params(const SimulationParams& sp);
SimulationParams unpack_params(ByteReader& in);

}  // namespace chute::core
