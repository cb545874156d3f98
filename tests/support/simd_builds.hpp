// For the tests that hold an engine unit's builds (the baseline target's, AVX2's and, for
// some units, AVX-512's, picked at run time: core/contact_batch.hpp) to the same bits.
#pragma once

#include <bit>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/contact_batch.hpp"

namespace chute::test {

// The unit's builds, named: the baseline one, and the AVX2 and AVX-512 ones where this CPU
// (and build) has them (a unit without an AVX-512 build passes nullptr).
template <class Function>
std::vector<std::pair<const char*, Function>> simd_builds(Function generic, Function avx2,
                                                          Function avx512 = nullptr) {
  std::vector<std::pair<const char*, Function>> builds{{"generic", generic}};
  if (core::batch_has_avx2()) builds.emplace_back("avx2", avx2);
  if (avx512 != nullptr && core::batch_has_avx512()) builds.emplace_back("avx512", avx512);
  return builds;
}

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace chute::test
