// SHA-256 state digest over canonical bytes: two states agree iff their digests agree.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/state.hpp"

namespace chute::core {

using Digest = std::array<std::uint8_t, 32>;

// Hashes, in id order: step, particle count, then per particle id, position, velocity,
// angular velocity, force, torque; then every pair history (ids, displacement) and every
// wall history. Doubles as their IEEE-754 bits, little-endian.
Digest state_digest(const State& state);

std::string to_hex(const Digest& d);

}  // namespace chute::core
