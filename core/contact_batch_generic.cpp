// evaluate_contact_batch's body built for the compiler's baseline target (SSE2 on
// x86-64), and the choice between it and the AVX2 and AVX-512 builds at run time.
#define CHUTE_BATCH_NAMESPACE generic
#define CHUTE_BATCH_WIDTH 4
#include "core/contact_batch_lanes.hpp"

namespace chute::core {

bool batch_has_avx2() {
#if defined(CHUTE_BATCH_AVX2)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

bool batch_has_avx512() {
#if defined(CHUTE_BATCH_AVX512)
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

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
