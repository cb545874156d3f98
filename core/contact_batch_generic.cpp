// evaluate_contact_batch's body built for the compiler's baseline target (SSE2 on
// x86-64), and the choice between it and the AVX2 and AVX-512 builds at run time.
#define CHUTE_BATCH_NAMESPACE generic
#define CHUTE_BATCH_WIDTH 4
#include "core/contact_batch_lanes.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace chute::core {

namespace {

// The instruction sets the engine's wide units are built for, narrowest first.
enum class Simd { baseline, avx2, avx512 };
constexpr const char* kSimdNames[] = {"baseline", "avx2", "avx512"};

Simd widest_available() {
#if defined(CHUTE_BATCH_AVX512)
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")) return Simd::avx512;
#endif
#if defined(CHUTE_BATCH_AVX2)
  if (__builtin_cpu_supports("avx2")) return Simd::avx2;
#endif
  return Simd::baseline;
}

// The widest available, or narrower where the environment asks for it (every build gives
// the same bits: this only chooses the speed, for a comparison or a CPU whose wide units
// are slow).
Simd in_use() {
  static const Simd simd = [] {
    const Simd have = widest_available();
    const char* asked = std::getenv("CHUTE_SIMD");
    if (asked == nullptr || *asked == '\0') return have;
    for (int s = 0; s <= static_cast<int>(Simd::avx512); ++s)
      if (std::string(asked) == kSimdNames[s]) return std::min(have, static_cast<Simd>(s));
    throw std::invalid_argument(std::string("environment variable CHUTE_SIMD is '") + asked +
                                "': expected baseline, avx2 or avx512");
  }();
  return simd;
}

}  // namespace

bool batch_has_avx2() { return in_use() >= Simd::avx2; }

bool batch_has_avx512() { return in_use() >= Simd::avx512; }

const char* simd_in_use() { return kSimdNames[static_cast<int>(in_use())]; }

namespace {
using BatchFunction = void (*)(const ContactCoefficients&, ContactBatch&, std::size_t, bool);

BatchFunction pick() {
  if (batch_has_avx512()) return avx512::evaluate;
  return batch_has_avx2() ? avx2::evaluate : generic::evaluate;
}
}  // namespace

void evaluate_contact_batch(const ContactCoefficients& c, ContactBatch& b, std::size_t n,
                            bool setup) {
  static const BatchFunction f = pick();
  f(c, b, n, setup);
}

}  // namespace chute::core
