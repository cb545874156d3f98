// The half-steps of core/kick_drift.hpp for AVX2: four particles per group, their
// twelve coordinates in three vectors (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3), each
// per-particle factor spread to its three lanes. Only the functions below are compiled for
// AVX2 (the target attribute, not a flag on the file), so that no inline function shared
// with the baseline code is ever emitted with AVX2 instructions. Never FMA: each lane's
// product and sum round as the scalar ones do.
#include "core/kick_drift.hpp"

#include "core/contact_batch.hpp"

#if defined(CHUTE_BATCH_AVX2)
#include <immintrin.h>

#include <cstring>
#include <limits>

namespace chute::core::avx2 {

namespace {

// a0 a1 a2 a3 spread to the lanes of the three vectors of four particles' coordinates
struct Spread {
  __m256d v0, v1, v2;
};
CHUTE_AVX2 inline Spread spread(const double* a) {
  const __m256d q = _mm256_loadu_pd(a);
  return {_mm256_permute4x64_pd(q, _MM_SHUFFLE(1, 0, 0, 0)),
          _mm256_permute4x64_pd(q, _MM_SHUFFLE(2, 2, 1, 1)),
          _mm256_permute4x64_pd(q, _MM_SHUFFLE(3, 3, 3, 2))};
}

// u + a g on one vector of coordinates (ParticleArrays::kick, lane by lane), twice where
// the closing kick comes first: the same product, added twice
CHUTE_AVX2 inline __m256d kicked(const double* u, __m256d a, const double* g, bool twice) {
  const __m256d ag = _mm256_mul_pd(a, _mm256_loadu_pd(g));
  const __m256d once = _mm256_add_pd(_mm256_loadu_pd(u), ag);
  return twice ? _mm256_add_pd(once, ag) : once;
}

}  // namespace

CHUTE_AVX2 bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last) {
  const ParticleArrays& a = s.a;
  const __m256d dt = _mm256_set1_pd(s.dt);
  // Per lane, the upper end of its coordinate's periodic range, and its lower end: z never
  // wraps, so its lanes get infinities no coordinate compares past.
  constexpr double inf = std::numeric_limits<double>::infinity();
  const __m256d upper0 = _mm256_setr_pd(s.lx, s.ly, inf, s.lx);
  const __m256d upper1 = _mm256_setr_pd(s.ly, inf, s.lx, s.ly);
  const __m256d upper2 = _mm256_setr_pd(inf, s.lx, s.ly, inf);
  const __m256d lower0 = _mm256_setr_pd(0.0, 0.0, -inf, 0.0);
  const __m256d lower1 = _mm256_setr_pd(0.0, -inf, 0.0, 0.0);
  const __m256d lower2 = _mm256_setr_pd(-inf, 0.0, 0.0, -inf);
  // A group none of whose squared displacements (taken without the minimum image, which
  // only shortens them) sums past this cannot hold a particle past the limit: the margin
  // covers the different order of the sums' roundings.
  const double clear = s.skin.limit * (1.0 - 1e-12);
  bool moved = false;
  std::size_t k = first;
  for (; k + 4 <= last; k += 4) {
    std::uint32_t frozen;
    std::memcpy(&frozen, a.frozen + k, 4);
    if (frozen != 0) {
      for (std::size_t q = k; q < k + 4; ++q) moved |= s.one(q);
      continue;
    }
    double* v = a.v[k].data();
    double* x = a.x[k].data();
    double* w = a.w[k].data();
    const bool twice = s.closing;
    const Spread am = spread(a.dtf_over_m + k);
    const __m256d v0 = kicked(v, am.v0, a.f[k].data(), twice);
    const __m256d v1 = kicked(v + 4, am.v1, a.f[k].data() + 4, twice);
    const __m256d v2 = kicked(v + 8, am.v2, a.f[k].data() + 8, twice);
    _mm256_storeu_pd(v, v0);
    _mm256_storeu_pd(v + 4, v1);
    _mm256_storeu_pd(v + 8, v2);
    const __m256d p0 = _mm256_add_pd(_mm256_loadu_pd(x), _mm256_mul_pd(dt, v0));
    const __m256d p1 = _mm256_add_pd(_mm256_loadu_pd(x + 4), _mm256_mul_pd(dt, v1));
    const __m256d p2 = _mm256_add_pd(_mm256_loadu_pd(x + 8), _mm256_mul_pd(dt, v2));
    _mm256_storeu_pd(x, p0);
    _mm256_storeu_pd(x + 4, p1);
    _mm256_storeu_pd(x + 8, p2);
    const Spread ai = spread(a.dtf_rot_over_i + k);
    _mm256_storeu_pd(w, kicked(w, ai.v0, a.t[k].data(), twice));
    _mm256_storeu_pd(w + 4, kicked(w + 4, ai.v1, a.t[k].data() + 4, twice));
    _mm256_storeu_pd(w + 8, kicked(w + 8, ai.v2, a.t[k].data() + 8, twice));

    // Outside [0, L) in x or y (or a NaN there: neither comparison holds, as in wrap_once,
    // so it stays): the scalar wrap on the stored drift, and the scalar check.
    const __m256d out = _mm256_or_pd(
        _mm256_or_pd(_mm256_or_pd(_mm256_cmp_pd(p0, upper0, _CMP_GE_OQ),
                                  _mm256_cmp_pd(p0, lower0, _CMP_LT_OQ)),
                     _mm256_or_pd(_mm256_cmp_pd(p1, upper1, _CMP_GE_OQ),
                                  _mm256_cmp_pd(p1, lower1, _CMP_LT_OQ))),
        _mm256_or_pd(_mm256_cmp_pd(p2, upper2, _CMP_GE_OQ), _mm256_cmp_pd(p2, lower2, _CMP_LT_OQ)));
    const bool wraps = _mm256_movemask_pd(out) != 0;
    if (wraps)
      for (std::size_t q = k; q < k + 4; ++q) {
        wrap_once(a.x[q][0], s.lx, a.image_x[q]);
        wrap_once(a.x[q][1], s.ly, a.image_y[q]);
      }
    if (!s.built) continue;
    if (!wraps) {
      const double* b = s.built[k].data();
      const __m256d e0 = _mm256_sub_pd(p0, _mm256_loadu_pd(b));
      const __m256d e1 = _mm256_sub_pd(p1, _mm256_loadu_pd(b + 4));
      const __m256d e2 = _mm256_sub_pd(p2, _mm256_loadu_pd(b + 8));
      const __m256d sq = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e0, e0), _mm256_mul_pd(e1, e1)),
                                        _mm256_mul_pd(e2, e2));
      const __m128d half = _mm_add_pd(_mm256_castpd256_pd128(sq), _mm256_extractf128_pd(sq, 1));
      const double sum = _mm_cvtsd_f64(_mm_add_sd(half, _mm_unpackhi_pd(half, half)));
      if (sum <= clear) continue;  // (a NaN is not, and goes to the exact check)
    }
    for (std::size_t q = k; q < k + 4; ++q) moved |= s.skin.moved_past(a.x[q], s.built[q]);
  }
  for (; k < last; ++k) moved |= s.one(k);
  return moved;
}

CHUTE_AVX2 void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last) {
  std::size_t k = first;
  for (; k + 4 <= last; k += 4) {
    std::uint32_t frozen;
    std::memcpy(&frozen, a.frozen + k, 4);
    if (frozen != 0) {
      generic::closing_kick(a, k, k + 4);
      continue;
    }
    double* v = a.v[k].data();
    double* w = a.w[k].data();
    const Spread am = spread(a.dtf_over_m + k), ai = spread(a.dtf_rot_over_i + k);
    _mm256_storeu_pd(v, kicked(v, am.v0, a.f[k].data(), false));
    _mm256_storeu_pd(v + 4, kicked(v + 4, am.v1, a.f[k].data() + 4, false));
    _mm256_storeu_pd(v + 8, kicked(v + 8, am.v2, a.f[k].data() + 8, false));
    _mm256_storeu_pd(w, kicked(w, ai.v0, a.t[k].data(), false));
    _mm256_storeu_pd(w + 4, kicked(w + 4, ai.v1, a.t[k].data() + 4, false));
    _mm256_storeu_pd(w + 8, kicked(w + 8, ai.v2, a.t[k].data() + 8, false));
  }
  generic::closing_kick(a, k, last);
}

}  // namespace chute::core::avx2

#endif  // CHUTE_BATCH_AVX2
