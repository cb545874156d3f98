// Counter-based random numbers: a pure function of (seed, stream, purpose, counter).
//
// Every random draw in Chute is addressed by what it is for (e.g. "radius of particle 17"),
// so the value never depends on how many draws happened before it, on the thread that makes
// it, or on the standard library (std::*_distribution output differs between them).
#pragma once

#include <cstdint>

namespace chute::core {

// What a draw is for; part of the key so different uses never share a stream.
enum class Purpose : std::uint64_t {
  radius = 1,
  base_position = 2,
  base_coarse_position = 3,
  base_coarse_radius = 7,
  block_jitter = 4,
  block_order = 5,
  velocity = 6,
  perturbation = 8,  // a fork's velocity perturbation (provenance/run/fork.hpp), keyed by member
  test = 99,
};

// SplitMix64's finalizer: a bijective avalanche mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// 64 random bits for the key. Each key component is folded in with its own odd constant so
// that swapping two components gives an unrelated value.
constexpr std::uint64_t random_bits(std::uint64_t seed, std::uint64_t stream, Purpose purpose,
                                    std::uint64_t counter = 0) {
  std::uint64_t h = mix64(seed ^ 0x9e3779b97f4a7c15ULL);
  h = mix64(h ^ (stream * 0xd1b54a32d192ed03ULL));
  h = mix64(h ^ (static_cast<std::uint64_t>(purpose) * 0xaef17502108ef2d9ULL));
  h = mix64(h ^ (counter * 0xcb0af0ab3d5c1f3bULL + 0x632be59bd9b4e019ULL));
  return h;
}

// Uniform in [0, 1) with 53 random bits: exact and identical on every platform.
constexpr double uniform01(std::uint64_t seed, std::uint64_t stream, Purpose purpose,
                           std::uint64_t counter = 0) {
  return static_cast<double>(random_bits(seed, stream, purpose, counter) >> 11) * 0x1.0p-53;
}

// Uniform in [lo, hi).
constexpr double uniform(double lo, double hi, std::uint64_t seed, std::uint64_t stream,
                         Purpose purpose, std::uint64_t counter = 0) {
  return lo + (hi - lo) * uniform01(seed, stream, purpose, counter);
}

}  // namespace chute::core
