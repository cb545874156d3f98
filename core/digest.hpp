// SHA-256 state digest over canonical bytes of the dynamic state: equal digests mean equal
// positions, velocities, spins, forces, torques and contact histories (up to SHA-256
// collisions), not equal states in every field. It does not hash the radii, masses,
// species, the frozen flags, the periodic image counters or the box: a change of mass or of
// the frozen flag shows in the following steps' forces and velocities, a change of radius
// in the contacts; two states that differ only in those fields at one step share its
// digest. The checkpoint object (storage/checkpoint.hpp) holds every field, and its address
// covers them all.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/state.hpp"

namespace chute::core {

using Digest = std::array<std::uint8_t, 32>;

// Hashes, in id order: step, particle count, then per particle id, position, velocity,
// angular velocity, force, torque (the fields of codec::digest in core/particle_fields.hpp);
// then every pair history (ids, displacement) and every wall history. Doubles as their
// IEEE-754 bits, little-endian.
Digest state_digest(const State& state);

std::string to_hex(const Digest& d);

}  // namespace chute::core
