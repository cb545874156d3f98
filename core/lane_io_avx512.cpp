// The lanes' fill of core/lane_io.hpp for AVX-512 (F and VL): the same copies as the AVX2
// build, four pairs at a time, but each pair's relative motion is computed as its data is
// loaded (x and y in one 128-bit vector, z in another; each lane's subtraction, products
// and sum the scalar ones), and the four pairs are transposed at the end. The 28 vectors
// this holds need the 32 registers of AVX-512: with AVX2's 16 they are spilled (48 stack
// accesses in the function against 11), and the fill is no faster than the AVX2 build's.
// Only the function marked below is compiled for AVX-512 (core/contact_batch.hpp). Never
// FMA.
#include "core/lane_io.hpp"

#if defined(CHUTE_BATCH_AVX512)
#include <immintrin.h>

namespace chute::core::avx512 {

namespace {

// a[l] = (p_l, q_l), l = 0..3, to p = (p_0 .. p_3) and q = (q_0 .. q_3)
CHUTE_AVX512 inline void rows(const __m128d* a, double* p, double* q) {
  const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(a[0]), a[2], 1);
  const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(a[1]), a[3], 1);
  _mm256_storeu_pd(p, _mm256_unpacklo_pd(lo, hi));
  _mm256_storeu_pd(q, _mm256_unpackhi_pd(lo, hi));
}

// The low lanes of a[0..3] to p
CHUTE_AVX512 inline void row(const __m128d* a, double* p) {
  const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(a[0]), a[2], 1);
  const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(a[1]), a[3], 1);
  _mm256_storeu_pd(p, _mm256_unpacklo_pd(lo, hi));
}

}  // namespace

CHUTE_AVX512 void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                             ContactBatch& b) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  // local copies: kept in registers, never reloaded after the lanes' stores
  const PairRecord* const pair = io.pair;
  // three doubles per particle (no member access: the arrays may be empty, and null)
  const double* const v = reinterpret_cast<const double*>(io.v);
  const double* const w = reinterpret_cast<const double*>(io.w);
  const double* const r = io.r;
  const double* const spring = io.spring;
  std::size_t m = 0;
  for (; m + 4 <= n; m += 4) {
    __m128d re[4], vxy[4], vz[4], wxy[4], wz[4], hxy[4], hz[4];
    for (int l = 0; l < 4; ++l) {
      const std::uint32_t k = listed[m + l];
      const PairRecord& pr = pair[k];
      const std::size_t i = 3 * static_cast<std::size_t>(pr.i);
      const std::size_t j = 3 * static_cast<std::size_t>(pr.j);
      re[l] = _mm_loadu_pd(&pr.radsum);  // radsum and eta_n sit side by side
      vxy[l] = _mm_sub_pd(_mm_loadu_pd(v + i), _mm_loadu_pd(v + j));
      vz[l] = _mm_sub_sd(_mm_load_sd(v + i + 2), _mm_load_sd(v + j + 2));
      const __m128d ri = _mm_loaddup_pd(r + pr.i), rj = _mm_loaddup_pd(r + pr.j);
      wxy[l] = _mm_add_pd(_mm_mul_pd(ri, _mm_loadu_pd(w + i)), _mm_mul_pd(rj, _mm_loadu_pd(w + j)));
      wz[l] = _mm_add_sd(_mm_mul_sd(ri, _mm_load_sd(w + i + 2)),
                         _mm_mul_sd(rj, _mm_load_sd(w + j + 2)));
      const double* h = spring + 3 * static_cast<std::size_t>(k);
      hxy[l] = _mm_loadu_pd(h);
      hz[l] = _mm_load_sd(h + 2);
    }
    rows(re, b.radsum + m, b.eta_n + m);
    rows(vxy, b.vr0 + m, b.vr1 + m);
    row(vz, b.vr2 + m);
    rows(wxy, b.wr0 + m, b.wr1 + m);
    row(wz, b.wr2 + m);
    rows(hxy, b.h0 + m, b.h1 + m);
    row(hz, b.h2 + m);
  }
  for (; m < n; ++m) fill_lane(io, listed, m, b);
}

}  // namespace chute::core::avx512

#endif  // CHUTE_BATCH_AVX512
