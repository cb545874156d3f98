#include "core/contact_lanes.hpp"

#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define CHUTE_HAVE_AVX_LANES 1
#endif

namespace chute::core {

namespace {

bool decide_lanes() {
#ifdef CHUTE_HAVE_AVX_LANES
  const char* env = std::getenv("CHUTE_KERNEL");
  if (env && std::strcmp(env, "portable") == 0) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx");
#else
  return false;
#endif
}

}  // namespace

bool contact_lanes_enabled() {
  static const bool on = decide_lanes();
  return on;
}

const char* contact_kernel_isa() {
  return contact_lanes_enabled() ? "avx" : "portable";
}

#ifdef CHUTE_HAVE_AVX_LANES

namespace {
using V = __m256d;
#define CHUTE_AVX __attribute__((target("avx"), always_inline)) inline
CHUTE_AVX V ld(const double* p) {
  return _mm256_load_pd(p);
}
CHUTE_AVX void st(double* p, V v) {
  _mm256_store_pd(p, v);
}
CHUTE_AVX V set(double x) {
  return _mm256_set1_pd(x);
}
CHUTE_AVX V neg(V x) {
  return _mm256_xor_pd(x, _mm256_set1_pd(-0.0));
}  // -x, exact
CHUTE_AVX V fabs_(V x) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}  // std::fabs
CHUTE_AVX V add(V x, V y) {
  return _mm256_add_pd(x, y);
}
CHUTE_AVX V sub(V x, V y) {
  return _mm256_sub_pd(x, y);
}
CHUTE_AVX V mul(V x, V y) {
  return _mm256_mul_pd(x, y);
}
CHUTE_AVX V div(V x, V y) {
  return _mm256_div_pd(x, y);
}
CHUTE_AVX V sqrt_(V x) {
  return _mm256_sqrt_pd(x);
}
CHUTE_AVX V gt(V x, V y) {
  return _mm256_cmp_pd(x, y, _CMP_GT_OQ);
}  // x > y
CHUTE_AVX V ne(V x, V y) {
  return _mm256_cmp_pd(x, y, _CMP_NEQ_UQ);
}  // x != y
CHUTE_AVX V sel(V mask, V yes, V no) {
  return _mm256_blendv_pd(no, yes, mask);
}
// a*x + b*y + c*z, left to right as the scalar code writes it
CHUTE_AVX V dot(V a, V x, V b, V y, V c, V z) {
  return add(add(mul(a, x), mul(b, y)), mul(c, z));
}
#undef CHUTE_AVX
}  // namespace

// Each line mirrors the scalar kernel's line of the same name; the comments give the scalar
// expression where the order of operations matters.
__attribute__((target("avx"))) void evaluate_contacts_lanes(const ContactCoefficients& c,
                                                            ContactLanes& b, bool setup) {
  const V r = sqrt_(ld(b.rsq));
  const V rinv = div(set(1.0), r);
  const V nx = mul(ld(b.d[0]), rinv), ny = mul(ld(b.d[1]), rinv), nz = mul(ld(b.d[2]), rinv);

  const V vr0 = ld(b.vr[0]), vr1 = ld(b.vr[1]), vr2 = ld(b.vr[2]);
  const V vnnr = dot(vr0, nx, vr1, ny, vr2, nz);
  const V vn1 = mul(nx, vnnr), vn2 = mul(ny, vnnr), vn3 = mul(nz, vnnr);
  const V delta = sub(ld(b.radsum), r);
  const V eta_n = ld(b.eta_n);
  const V f_elastic = mul(set(c.k_n), delta);
  const V f_damp = mul(neg(eta_n), vnnr);  // -eta_n * vnnr
  const V fn_total = add(f_elastic, f_damp);
  const V fs_crit = mul(set(c.friction), fabs_(fn_total));

  const V wr0 = ld(b.wr[0]), wr1 = ld(b.wr[1]), wr2 = ld(b.wr[2]);
  const V vt1 = sub(vr0, vn1), vt2 = sub(vr1, vn2), vt3 = sub(vr2, vn3);
  const V vtr1 = sub(vt1, sub(mul(nz, wr1), mul(ny, wr2)));
  const V vtr2 = sub(vt2, sub(mul(nx, wr2), mul(nz, wr0)));
  const V vtr3 = sub(vt3, sub(mul(ny, wr0), mul(nx, wr1)));
  const V damp_t = mul(set(c.tangential_damping), eta_n);
  const V k_t = set(c.k_t);

  V h0 = ld(b.h[0]), h1 = ld(b.h[1]), h2 = ld(b.h[2]);
  if (!setup) {
    const V rsht = dot(h0, nx, h1, ny, h2, nz);
    // std::fabs(rsht) * c.k_t > kFrameUpdateEpsilon * fs_crit
    const V rotate = gt(mul(fabs_(rsht), k_t), mul(set(kFrameUpdateEpsilon), fs_crit));
    const V shrmag = sqrt_(dot(h0, h0, h1, h1, h2, h2));
    const V p0 = sub(h0, mul(rsht, nx)), p1 = sub(h1, mul(rsht, ny)), p2 = sub(h2, mul(rsht, nz));
    const V prjmag = sqrt_(dot(p0, p0, p1, p1, p2, p2));
    const V scale = sel(gt(prjmag, set(0.0)), div(shrmag, prjmag), set(0.0));
    h0 = sel(rotate, mul(p0, scale), h0);
    h1 = sel(rotate, mul(p1, scale), h1);
    h2 = sel(rotate, mul(p2, scale), h2);
    const V dt = set(c.dt);
    h0 = add(h0, mul(vtr1, dt));
    h1 = add(h1, mul(vtr2, dt));
    h2 = add(h2, mul(vtr3, dt));
  }

  // fs1 = -damp_t * vtr1; fs1 -= c.k_t * h[0]
  const V ndamp_t = neg(damp_t);
  V fs1 = sub(mul(ndamp_t, vtr1), mul(k_t, h0));
  V fs2 = sub(mul(ndamp_t, vtr2), mul(k_t, h1));
  V fs3 = sub(mul(ndamp_t, vtr3), mul(k_t, h2));

  const V fs = sqrt_(dot(fs1, fs1, fs2, fs2, fs3, fs3));
  const V cap = gt(fs, fs_crit);
  if (_mm256_movemask_pd(cap) != 0) {
    const V ratio = div(fs_crit, fs);
    if (c.k_t > 0.0) {
      const V shrmag = sqrt_(dot(h0, h0, h1, h1, h2, h2));
      const V spring = _mm256_and_pd(cap, ne(shrmag, set(0.0)));
      const V none = _mm256_andnot_pd(spring, cap);  // capped, no spring: no force
      // h[0] = -1.0 / c.k_t * (fs_crit * fs1 / fs + damp_t * vtr1)
      const V m = set(-1.0 / c.k_t);
      h0 = sel(spring, mul(m, add(div(mul(fs_crit, fs1), fs), mul(damp_t, vtr1))), h0);
      h1 = sel(spring, mul(m, add(div(mul(fs_crit, fs2), fs), mul(damp_t, vtr2))), h1);
      h2 = sel(spring, mul(m, add(div(mul(fs_crit, fs3), fs), mul(damp_t, vtr3))), h2);
      fs1 = sel(spring, mul(fs1, ratio), fs1);
      fs2 = sel(spring, mul(fs2, ratio), fs2);
      fs3 = sel(spring, mul(fs3, ratio), fs3);
      const V zero = set(0.0);
      fs1 = sel(none, zero, fs1);
      fs2 = sel(none, zero, fs2);
      fs3 = sel(none, zero, fs3);
    } else {
      fs1 = sel(cap, mul(fs1, ratio), fs1);
      fs2 = sel(cap, mul(fs2, ratio), fs2);
      fs3 = sel(cap, mul(fs3, ratio), fs3);
    }
  }
  st(b.h[0], h0);
  st(b.h[1], h1);
  st(b.h[2], h2);

  st(b.f[0], add(mul(nx, fn_total), fs1));
  st(b.f[1], add(mul(ny, fn_total), fs2));
  st(b.f[2], add(mul(nz, fn_total), fs3));
  st(b.tor[0], sub(mul(ny, fs3), mul(nz, fs2)));
  st(b.tor[1], sub(mul(nz, fs1), mul(nx, fs3)));
  st(b.tor[2], sub(mul(nx, fs2), mul(ny, fs1)));
  st(b.half_overlap, mul(set(0.5), delta));
}

#else

// No vector form on this target: contact_lanes_enabled() is false, so this is unreachable;
// it runs the scalar kernel lane by lane all the same.
void evaluate_contacts_lanes(const ContactCoefficients& c, ContactLanes& b, bool setup) {
  for (int l = 0; l < kContactLanes; ++l) {
    const double d[3] = {b.d[0][l], b.d[1][l], b.d[2][l]};
    const double vr[3] = {b.vr[0][l], b.vr[1][l], b.vr[2][l]};
    const double wr[3] = {b.wr[0][l], b.wr[1][l], b.wr[2][l]};
    double h[3] = {b.h[0][l], b.h[1][l], b.h[2][l]};
    ContactResult out;
    evaluate_contact(c, d, b.rsq[l], b.radsum[l], vr, wr, b.eta_n[l], h, setup, out);
    for (int a = 0; a < 3; ++a) {
      b.h[a][l] = h[a];
      b.f[a][l] = out.f[a];
      b.tor[a][l] = out.tor[a];
    }
    b.half_overlap[l] = out.half_overlap;
  }
}

#endif

}  // namespace chute::core
