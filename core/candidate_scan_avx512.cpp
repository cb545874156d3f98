// The distance test of core/candidate_scan.hpp for AVX-512F: eight candidates per
// instruction. Only the functions marked CHUTE_AVX512 are compiled for AVX-512
// (core/contact_batch.hpp). Never FMA. Each lane runs scan_one's operations in its order, as
// in the AVX2 build (core/candidate_scan_avx2.cpp); the touching lanes are packed to the
// front by the compress instruction instead of a permutation table.
#include "core/candidate_scan.hpp"

#if defined(CHUTE_BATCH_AVX512)
// GCC 12's AVX-512 headers trip its own -Wmaybe-uninitialized on _mm512_undefined_pd
// (GCC bug 105593), wherever the intrinsics are inlined. (Clang has no such warning.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include <cstring>

namespace chute::core::avx512 {

namespace {

// For each 8-bit mask of touching lanes, the eight lanes' touching flags as bytes, in
// memory order.
struct FlagBytes {
  std::uint64_t of[256];
  FlagBytes() : of{} {
    for (unsigned m = 0; m < 256; ++m)
      for (unsigned l = 0; l < 8; ++l) of[m] |= static_cast<std::uint64_t>(m >> l & 1) << (8 * l);
  }
};

const FlagBytes& flag_bytes() {
  static const FlagBytes t;
  return t;
}

// minimum_image on eight lanes: dx > half gives dx - length, dx < low gives dx + length
// (never both, as low < 0 < half; NaN takes neither, as in the scalar comparisons).
CHUTE_AVX512 inline __m512d image(__m512d dx, __m512d length, __m512d half, __m512d low) {
  const __mmask8 above = _mm512_cmp_pd_mask(dx, half, _CMP_GT_OQ);
  const __mmask8 below = _mm512_cmp_pd_mask(dx, low, _CMP_LT_OQ);
  return _mm512_mask_add_pd(_mm512_mask_sub_pd(dx, above, dx, length), below, dx, length);
}

// Four 128-bit pairs as one vector, a in the lowest quarter.
CHUTE_AVX512 inline __m512d quarters(__m128d a, __m128d b, __m128d c, __m128d d) {
  const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(a), b, 1);
  const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(c), d, 1);
  return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
}

}  // namespace

CHUTE_AVX512 std::size_t scan_candidates(const CandidateScan& s, std::size_t first,
                                         std::size_t last, ContactBatch& b,
                                         std::uint32_t* listed) {
  const FlagBytes& flags = flag_bytes();
  const __m512d lx = _mm512_set1_pd(s.separation.lx), ly = _mm512_set1_pd(s.separation.ly);
  const __m512d half_x = _mm512_set1_pd(s.separation.half_lx);
  const __m512d half_y = _mm512_set1_pd(s.separation.half_ly);
  const __m512d low_x = _mm512_set1_pd(s.separation.low_x);
  const __m512d low_y = _mm512_set1_pd(s.separation.low_y);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0);
  const double* x = s.x;
  std::size_t n = 0, k = first;
  for (; k + 8 <= last; k += 8) {
    // Each candidate's x and y differences in one 128-bit subtraction, z in another, then
    // the eight candidates' components transposed into one vector each.
    __m128d xy[8], z[8];
    for (int l = 0; l < 8; ++l) {
      const double* xi = x + s.offsets[2 * (k + l)];
      const double* xj = x + s.offsets[2 * (k + l) + 1];
      xy[l] = _mm_sub_pd(_mm_loadu_pd(xi), _mm_loadu_pd(xj));
      z[l] = _mm_sub_sd(_mm_load_sd(xi + 2), _mm_load_sd(xj + 2));
    }
    const __m512d even = quarters(xy[0], xy[2], xy[4], xy[6]);  // x0 y0 x2 y2 ...
    const __m512d odd = quarters(xy[1], xy[3], xy[5], xy[7]);   // x1 y1 x3 y3 ...
    const __m512d dx = image(_mm512_unpacklo_pd(even, odd), lx, half_x, low_x);  // 0 .. 7
    const __m512d dy = image(_mm512_unpackhi_pd(even, odd), ly, half_y, low_y);
    const __m512d dz = quarters(_mm_unpacklo_pd(z[0], z[1]), _mm_unpacklo_pd(z[2], z[3]),
                                _mm_unpacklo_pd(z[4], z[5]), _mm_unpacklo_pd(z[6], z[7]));
    const __m512d rsq = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    // !(rsq >= reach^2): true where unordered, so a NaN counts as touching
    const __mmask8 touches =
        _mm512_cmp_pd_mask(rsq, _mm512_loadu_pd(s.reach_sq + k), _CMP_NGE_UQ);

    _mm512_storeu_pd(b.d0 + n, _mm512_maskz_compress_pd(touches, dx));
    _mm512_storeu_pd(b.d1 + n, _mm512_maskz_compress_pd(touches, dy));
    _mm512_storeu_pd(b.d2 + n, _mm512_maskz_compress_pd(touches, dz));
    _mm512_storeu_pd(b.rsq + n, _mm512_maskz_compress_pd(touches, rsq));
    const __m512i ks = _mm512_add_epi32(lane, _mm512_set1_epi32(static_cast<int>(k)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(listed + n),
                        _mm512_castsi512_si256(_mm512_maskz_compress_epi32(touches, ks)));
    n += static_cast<std::size_t>(__builtin_popcount(touches));

    // The eight flags as bytes; where one changed (rare), each lane as scan_one does it.
    std::uint64_t was;
    std::memcpy(&was, s.flags.touching + k, 8);
    if (was != flags.of[touches])
      for (int l = 0; l < 8; ++l) s.flags.update(k + l, touches >> l & 1);
  }
  for (; k < last; ++k) n = scan_one(s, k, n, b, listed);
  return n;
}

}  // namespace chute::core::avx512

#endif  // CHUTE_BATCH_AVX512
