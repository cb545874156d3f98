// The half-steps of core/kick_drift.hpp for the baseline target, and the choice
// between it and the AVX2 build (core/kick_drift_avx2.cpp) at run time.
#include "core/kick_drift.hpp"

#include "core/contact_batch.hpp"

namespace chute::core {

namespace generic {
bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last) {
  bool moved = false;
  for (std::size_t k = first; k < last; ++k) moved |= s.one(k);
  return moved;
}
void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last) {
  for (std::size_t k = first; k < last; ++k) {
    if (a.frozen[k]) continue;
    a.kick_velocity(k);
    a.kick_spin(k);
  }
}
}  // namespace generic

#if !defined(CHUTE_BATCH_AVX2)
namespace avx2 {
bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last) {
  return generic::kick_drift(s, first, last);
}
void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last) {
  generic::closing_kick(a, first, last);
}
}  // namespace avx2
#endif

bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last) {
  static const bool wide = batch_has_avx2();
  return wide ? avx2::kick_drift(s, first, last) : generic::kick_drift(s, first, last);
}

void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last) {
  static const bool wide = batch_has_avx2();
  wide ? avx2::closing_kick(a, first, last) : generic::closing_kick(a, first, last);
}

}  // namespace chute::core
