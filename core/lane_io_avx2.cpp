// The lane copies of core/lane_io.hpp for AVX2: four pairs at a time, each pair's
// three-vectors loaded and transposed into one vector per component, and back. Only the
// functions marked CHUTE_AVX2 are compiled for AVX2 (core/contact_batch.hpp). Never FMA.
#include "core/lane_io.hpp"

#if defined(CHUTE_BATCH_AVX2)
#include <immintrin.h>

namespace chute::core::avx2 {

namespace {

struct Columns {
  __m256d x, y, z;
};

// The three-vectors at p[0..3] (three doubles each) as one vector per component.
CHUTE_AVX2 inline Columns columns(const double* const p[4]) {
  const __m256d ac = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p[0])),
                                          _mm_loadu_pd(p[2]), 1);  // x0 y0 x2 y2
  const __m256d bd = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p[1])),
                                          _mm_loadu_pd(p[3]), 1);  // x1 y1 x3 y3
  const __m128d z01 = _mm_loadh_pd(_mm_load_sd(p[0] + 2), p[1] + 2);
  const __m128d z23 = _mm_loadh_pd(_mm_load_sd(p[2] + 2), p[3] + 2);
  return {_mm256_unpacklo_pd(ac, bd), _mm256_unpackhi_pd(ac, bd),
          _mm256_insertf128_pd(_mm256_castpd128_pd256(z01), z23, 1)};
}

// Lane l of v to p[l][offset].
CHUTE_AVX2 inline void store_lanes(double* const p[4], __m256d v, int offset) {
  const __m128d v01 = _mm256_castpd256_pd128(v), v23 = _mm256_extractf128_pd(v, 1);
  _mm_store_sd(p[0] + offset, v01);
  _mm_storeh_pd(p[1] + offset, v01);
  _mm_store_sd(p[2] + offset, v23);
  _mm_storeh_pd(p[3] + offset, v23);
}

// The inverse: lane l of x, y, z to p[l][0..2].
CHUTE_AVX2 inline void store_columns(double* const p[4], __m256d x, __m256d y, __m256d z) {
  const __m256d lo = _mm256_unpacklo_pd(x, y);  // x0 y0 x2 y2
  const __m256d hi = _mm256_unpackhi_pd(x, y);  // x1 y1 x3 y3
  _mm_storeu_pd(p[0], _mm256_castpd256_pd128(lo));
  _mm_storeu_pd(p[1], _mm256_castpd256_pd128(hi));
  _mm_storeu_pd(p[2], _mm256_extractf128_pd(lo, 1));
  _mm_storeu_pd(p[3], _mm256_extractf128_pd(hi, 1));
  store_lanes(p, z, 2);
}

}  // namespace

CHUTE_AVX2 void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                           ContactBatch& b) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  // local copies: kept in registers, never reloaded after the lanes' stores
  const PairRecord* const pair = io.pair;
  const Vec3* const v = io.v;
  const Vec3* const w = io.w;
  const double* const r = io.r;
  const double* const spring = io.spring;
  std::size_t m = 0;
  for (; m + 4 <= n; m += 4) {
    const PairRecord* pr[4];
    const double *vi[4], *vj[4], *wi[4], *wj[4], *h[4];
    for (int l = 0; l < 4; ++l) {
      pr[l] = pair + listed[m + l];
      vi[l] = v[pr[l]->i].data(), vj[l] = v[pr[l]->j].data();
      wi[l] = w[pr[l]->i].data(), wj[l] = w[pr[l]->j].data();
      h[l] = spring + 3 * static_cast<std::size_t>(listed[m + l]);
    }
    // radsum and eta_n sit side by side in each record
    const __m256d re02 = _mm256_insertf128_pd(
        _mm256_castpd128_pd256(_mm_loadu_pd(&pr[0]->radsum)), _mm_loadu_pd(&pr[2]->radsum), 1);
    const __m256d re13 = _mm256_insertf128_pd(
        _mm256_castpd128_pd256(_mm_loadu_pd(&pr[1]->radsum)), _mm_loadu_pd(&pr[3]->radsum), 1);
    _mm256_storeu_pd(b.radsum + m, _mm256_unpacklo_pd(re02, re13));
    _mm256_storeu_pd(b.eta_n + m, _mm256_unpackhi_pd(re02, re13));
    const Columns a = columns(vi), c = columns(vj);
    _mm256_storeu_pd(b.vr0 + m, _mm256_sub_pd(a.x, c.x));
    _mm256_storeu_pd(b.vr1 + m, _mm256_sub_pd(a.y, c.y));
    _mm256_storeu_pd(b.vr2 + m, _mm256_sub_pd(a.z, c.z));
    const __m256d ri = _mm256_setr_pd(r[pr[0]->i], r[pr[1]->i], r[pr[2]->i], r[pr[3]->i]);
    const __m256d rj = _mm256_setr_pd(r[pr[0]->j], r[pr[1]->j], r[pr[2]->j], r[pr[3]->j]);
    const Columns s = columns(wi), t = columns(wj);
    _mm256_storeu_pd(b.wr0 + m, _mm256_add_pd(_mm256_mul_pd(ri, s.x), _mm256_mul_pd(rj, t.x)));
    _mm256_storeu_pd(b.wr1 + m, _mm256_add_pd(_mm256_mul_pd(ri, s.y), _mm256_mul_pd(rj, t.y)));
    _mm256_storeu_pd(b.wr2 + m, _mm256_add_pd(_mm256_mul_pd(ri, s.z), _mm256_mul_pd(rj, t.z)));
    const Columns spring = columns(h);
    _mm256_storeu_pd(b.h0 + m, spring.x);
    _mm256_storeu_pd(b.h1 + m, spring.y);
    _mm256_storeu_pd(b.h2 + m, spring.z);
  }
  for (; m < n; ++m) fill_lane(io, listed, m, b);
}

CHUTE_AVX2 void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                            const ContactBatch& b) {
  static_assert(sizeof(ContactResult) == 7 * sizeof(double));
  double* const spring = io.spring;
  ContactResult* const slot = io.slot;
  std::size_t m = 0;
  for (; m + 4 <= n; m += 4) {
    double *h[4], *f[4], *tor[4], *out[4];
    for (int l = 0; l < 4; ++l) {
      const std::size_t k = listed[m + l];
      h[l] = spring + 3 * k;
      f[l] = slot[k].f;
      tor[l] = slot[k].tor;
      out[l] = &slot[k].half_overlap;
    }
    store_columns(h, _mm256_loadu_pd(b.h0 + m), _mm256_loadu_pd(b.h1 + m),
                  _mm256_loadu_pd(b.h2 + m));
    store_columns(f, _mm256_loadu_pd(b.f0 + m), _mm256_loadu_pd(b.f1 + m),
                  _mm256_loadu_pd(b.f2 + m));
    store_columns(tor, _mm256_loadu_pd(b.t0 + m), _mm256_loadu_pd(b.t1 + m),
                  _mm256_loadu_pd(b.t2 + m));
    store_lanes(out, _mm256_loadu_pd(b.half_overlap + m), 0);
  }
  for (; m < n; ++m) drain_lane(io, listed, m, b);
}

}  // namespace chute::core::avx2

#endif  // CHUTE_BATCH_AVX2
