// The gather of core/contact_gather.hpp for AVX2: a particle's force sum in one vector
// (fx fy fz, and a fourth lane that is never stored) and its torque sum in another. A
// slot is seven doubles (f, tor, half_overlap), so the four doubles from f hold the force
// and those from tor the torque, each with one more double in the fourth lane. Only the
// function below is compiled for AVX2 (the target attribute: core/contact_batch.hpp).
// Never FMA: each lane's product and sum round as the scalar ones do.
#include "core/contact_gather.hpp"

#include "core/contact_batch.hpp"

#if defined(CHUTE_BATCH_AVX2)
#include <immintrin.h>

#include <cstddef>
#include <type_traits>

namespace chute::core::avx2 {

static_assert(sizeof(ContactResult) == 7 * sizeof(double));
static_assert(std::is_standard_layout_v<ContactResult> && offsetof(ContactResult, f) == 0);

CHUTE_AVX2 void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last) {
  // local copies: kept in registers, never reloaded after a store
  const ParticleArrays a = g.a;
  const std::uint32_t* start = g.start;
  const GatherEntry* entry = g.touching_entries;
  const std::uint32_t* count = g.count;
  const std::uint8_t* stale = g.stale;
  // seven doubles per slot (no member access: with no pairs the array is null)
  const double* slot = reinterpret_cast<const double*>(g.slot);
  const bool has_wall = g.has_wall;
  const __m256d gravity = _mm256_setr_pd(g.gx, g.gy, g.gz, 0.0);
  for (std::size_t k = first; k < last; ++k) {
    if (a.frozen[k]) {
      a.f[k].setZero();
      a.t[k].setZero();
      continue;
    }
    if (stale[k]) g.refill(k);
    __m256d f = _mm256_setzero_pd(), t = _mm256_setzero_pd();
    const double rk = a.radius[k];
    // f += side * (the slot's force); t -= (rk - overlap/2) * (the slot's tor)
    auto add = [&](const double* c, __m256d side) CHUTE_AVX2 {
      f = _mm256_add_pd(f, _mm256_mul_pd(side, _mm256_loadu_pd(c)));
      const __m256d arm = _mm256_set1_pd(rk - c[6]);
      t = _mm256_sub_pd(t, _mm256_mul_pd(arm, _mm256_loadu_pd(c + 3)));
    };
    const GatherEntry* e = entry + start[k];
    for (const GatherEntry* end = e + count[k]; e != end; ++e)
      add(slot + 7 * static_cast<std::size_t>(e->slot), _mm256_broadcast_sd(kEntrySide + e->is_j));
    ContactResult wall;
    if (has_wall && g.wall_contact(k, wall)) add(wall.f, _mm256_set1_pd(1.0));
    f = _mm256_add_pd(f, _mm256_mul_pd(_mm256_set1_pd(a.mass[k]), gravity));
    double* fk = a.f[k].data();
    double* tk = a.t[k].data();
    _mm_storeu_pd(fk, _mm256_castpd256_pd128(f));
    _mm_store_sd(fk + 2, _mm256_extractf128_pd(f, 1));
    _mm_storeu_pd(tk, _mm256_castpd256_pd128(t));
    _mm_store_sd(tk + 2, _mm256_extractf128_pd(t, 1));
  }
}

}  // namespace chute::core::avx2

#endif  // CHUTE_BATCH_AVX2
