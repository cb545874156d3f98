// The body of evaluate_contact_batch, included by one source file per instruction set
// (contact_batch_avx512.cpp, contact_batch_avx2.cpp, contact_batch_generic.cpp), each of
// which defines CHUTE_BATCH_NAMESPACE and CHUTE_BATCH_WIDTH (doubles per vector: 8 for
// AVX-512, 4 otherwise). Read it beside evaluate_contact (core/contact_kernel.hpp): each
// line is that kernel's line on a vector of lanes, with its branches turned into selects.
//
// The law is a chain of dependent square roots and divisions (by their latencies, about
// 170 cycles from the distance to the force), so a vector's pairs take the chain's latency
// whatever the width: eight lanes per vector evaluate about twice the pairs in the same
// time (bench/results/round7.md). (Eight lanes
// as two AVX2 vectors do not: GCC's code for a vector twice the register's width spills
// and splits its comparisons into scalars.)
#include <cstring>

#include "core/contact_batch.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace chute::core::CHUTE_BATCH_NAMESPACE {
namespace {

constexpr std::size_t kWidth = CHUTE_BATCH_WIDTH;
using V = double __attribute__((vector_size(kWidth * sizeof(double))));
using M = decltype(V{} < V{});  // a mask per lane: all ones or zero
static_assert(ContactBatch::kLanes % kWidth == 0);

inline V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, V v) { std::memcpy(p, &v, sizeof v); }

// Correctly rounded in every lane, as std::sqrt is.
inline V sqrt_lanes(V x) {
#if defined(__AVX512F__) && CHUTE_BATCH_WIDTH == 8
  __m512d r;
  std::memcpy(&r, &x, sizeof r);
  r = _mm512_maskz_sqrt_pd(0xff, r);  // every lane (GCC 12's _mm512_sqrt_pd warns in its header)
  std::memcpy(&x, &r, sizeof r);
  return x;
#elif defined(__AVX__) && CHUTE_BATCH_WIDTH == 4
  return reinterpret_cast<V>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
#elif defined(__SSE2__) && CHUTE_BATCH_WIDTH == 4
  __m128d lo, hi;
  std::memcpy(&lo, &x, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&x) + sizeof lo, sizeof hi);
  lo = _mm_sqrt_pd(lo);
  hi = _mm_sqrt_pd(hi);
  V r;
  std::memcpy(&r, &lo, sizeof lo);
  std::memcpy(reinterpret_cast<char*>(&r) + sizeof lo, &hi, sizeof hi);
  return r;
#else
  V r;
  for (std::size_t l = 0; l < kWidth; ++l) r[l] = __builtin_sqrt(x[l]);
  return r;
#endif
}

// std::fabs: the sign bit cleared, nothing else touched.
inline V abs_lanes(V x) {
  const M sign_clear = M{} + 0x7fffffffffffffffLL;
  return reinterpret_cast<V>(reinterpret_cast<M>(x) & sign_clear);
}

// The tangential spring h of a step (the scalar kernel's expressions, lane by lane): turned
// into the contact plane keeping its length where it has a component along n worth
// removing, then stretched by the relative tangential velocity vtr over dt. Inlined into
// evaluate(), so that the lanes stay in registers.
[[gnu::always_inline]] inline void advance_spring(const ContactCoefficients& c, V nx, V ny, V nz,
                                                  V vtr1, V vtr2, V vtr3, V fs_crit, V& h0,
                                                  V& h1, V& h2) {
  const V zero{};
  const V rsht = h0 * nx + h1 * ny + h2 * nz;
  const M reproject = abs_lanes(rsht) * c.k_t > kFrameUpdateEpsilon * fs_crit;
  const V shrmag = sqrt_lanes(h0 * h0 + h1 * h1 + h2 * h2);
  V p0 = h0 - rsht * nx, p1 = h1 - rsht * ny, p2 = h2 - rsht * nz;
  const V prjmag = sqrt_lanes(p0 * p0 + p1 * p1 + p2 * p2);
  const V scale = prjmag > zero ? shrmag / prjmag : zero;
  p0 *= scale;
  p1 *= scale;
  p2 *= scale;
  h0 = reproject ? p0 : h0;
  h1 = reproject ? p1 : h1;
  h2 = reproject ? p2 : h2;
  h0 += vtr1 * c.dt;
  h1 += vtr2 * c.dt;
  h2 += vtr3 * c.dt;
}

}  // namespace

void evaluate(const ContactCoefficients& c, ContactBatch& b, std::size_t n, bool setup) {
  const V zero{};
  const double minus_inv_kt = -1.0 / c.k_t;  // the scalar kernel's -1.0 / c.k_t
  for (std::size_t l = 0; l < n; l += kWidth) {
    const V d0 = load(b.d0 + l), d1 = load(b.d1 + l), d2 = load(b.d2 + l);
    const V radsum = load(b.radsum + l), eta_n = load(b.eta_n + l);
    const V vr0 = load(b.vr0 + l), vr1 = load(b.vr1 + l), vr2 = load(b.vr2 + l);
    const V wr0 = load(b.wr0 + l), wr1 = load(b.wr1 + l), wr2 = load(b.wr2 + l);
    V h0 = load(b.h0 + l), h1 = load(b.h1 + l), h2 = load(b.h2 + l);

    const V r = sqrt_lanes(load(b.rsq + l));
    const V rinv = 1.0 / r;
    const V nx = d0 * rinv, ny = d1 * rinv, nz = d2 * rinv;

    const V vnnr = vr0 * nx + vr1 * ny + vr2 * nz;
    const V vn1 = nx * vnnr, vn2 = ny * vnnr, vn3 = nz * vnnr;
    const V delta = radsum - r;
    const V f_elastic = c.k_n * delta;
    const V f_damp = -eta_n * vnnr;
    const V fn_total = f_elastic + f_damp;
    const V fs_crit = c.friction * abs_lanes(fn_total);

    const V vt1 = vr0 - vn1, vt2 = vr1 - vn2, vt3 = vr2 - vn3;
    const V vtr1 = vt1 - (nz * wr1 - ny * wr2);
    const V vtr2 = vt2 - (nx * wr2 - nz * wr0);
    const V vtr3 = vt3 - (ny * wr0 - nx * wr1);
    const V damp_t = c.tangential_damping * eta_n;

    if (!setup) advance_spring(c, nx, ny, nz, vtr1, vtr2, vtr3, fs_crit, h0, h1, h2);

    V fs1 = -damp_t * vtr1, fs2 = -damp_t * vtr2, fs3 = -damp_t * vtr3;
    fs1 -= c.k_t * h0;
    fs2 -= c.k_t * h1;
    fs3 -= c.k_t * h2;

    const V fs = sqrt_lanes(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
    const M cap = fs > fs_crit;
    const V ratio = fs_crit / fs;
    if (c.k_t > 0.0) {
      // the kernel's sqrt(|h|^2) != 0 is |h|^2 != 0 (a sum of squares is +0, positive or
      // NaN): one square root fewer on the chain
      const V shrsq = h0 * h0 + h1 * h1 + h2 * h2;
      const M shorten = cap & (shrsq != zero);
      const M cut = cap & ~(shrsq != zero);
      const V n0 = minus_inv_kt * (fs_crit * fs1 / fs + damp_t * vtr1);
      const V n1 = minus_inv_kt * (fs_crit * fs2 / fs + damp_t * vtr2);
      const V n2 = minus_inv_kt * (fs_crit * fs3 / fs + damp_t * vtr3);
      h0 = shorten ? n0 : h0;
      h1 = shorten ? n1 : h1;
      h2 = shorten ? n2 : h2;
      fs1 = shorten ? fs1 * ratio : (cut ? zero : fs1);
      fs2 = shorten ? fs2 * ratio : (cut ? zero : fs2);
      fs3 = shorten ? fs3 * ratio : (cut ? zero : fs3);
    } else {
      fs1 = cap ? fs1 * ratio : fs1;
      fs2 = cap ? fs2 * ratio : fs2;
      fs3 = cap ? fs3 * ratio : fs3;
    }

    store(b.f0 + l, nx * fn_total + fs1);
    store(b.f1 + l, ny * fn_total + fs2);
    store(b.f2 + l, nz * fn_total + fs3);
    store(b.t0 + l, ny * fs3 - nz * fs2);
    store(b.t1 + l, nz * fs1 - nx * fs3);
    store(b.t2 + l, nx * fs2 - ny * fs1);
    store(b.half_overlap + l, 0.5 * delta);
    store(b.h0 + l, h0);
    store(b.h1 + l, h1);
    store(b.h2 + l, h2);
  }
}

}  // namespace chute::core::CHUTE_BATCH_NAMESPACE
