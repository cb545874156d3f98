// The distance test of core/candidate_scan.hpp for AVX2: four candidates per instruction.
// Only the functions marked CHUTE_AVX2 are compiled for AVX2 (the target attribute, not a
// flag on the file), so that no inline function shared with the baseline code is ever
// emitted with AVX2 instructions. Never FMA. Each lane runs scan_one's operations in its order: the
// subtraction, the minimum image as two comparisons and selects, the three products summed
// left to right, the comparison. Touching lanes are packed to the front by a permutation,
// so the listing has no branch.
#include "core/candidate_scan.hpp"

#if defined(CHUTE_BATCH_AVX2)
#include <immintrin.h>

#include <cstring>

namespace chute::core::avx2 {

namespace {

// For each 4-bit mask of touching lanes, the 32-bit lane indices that move those lanes
// (in order) to the front: `doubles` for four doubles (two 32-bit halves each), `indices`
// for four 32-bit values; and the four lanes' touching flags as bytes, in memory order.
struct PackTables {
  alignas(32) std::int32_t doubles[16][8];
  alignas(32) std::int32_t indices[16][8];
  std::uint32_t flag_bytes[16];
  PackTables() : doubles{}, indices{}, flag_bytes{} {
    for (int m = 0; m < 16; ++m) {
      for (int l = 0; l < 4; ++l) {
        const std::uint8_t flag = m >> l & 1;
        std::memcpy(reinterpret_cast<std::uint8_t*>(&flag_bytes[m]) + l, &flag, 1);
      }
      int n = 0;
      for (int l = 0; l < 4; ++l) {
        if (!(m >> l & 1)) continue;
        doubles[m][2 * n] = 2 * l;
        doubles[m][2 * n + 1] = 2 * l + 1;
        indices[m][n] = l;
        ++n;
      }
    }
  }
};

const PackTables& pack_tables() {
  static const PackTables t;
  return t;
}

// minimum_image on four lanes: dx > half gives dx - length, dx < low gives dx + length
// (never both, as low < 0 < half; NaN takes neither, as in the scalar comparisons).
CHUTE_AVX2 inline __m256d image(__m256d dx, __m256d length, __m256d half, __m256d low) {
  const __m256d above = _mm256_cmp_pd(dx, half, _CMP_GT_OQ);
  const __m256d below = _mm256_cmp_pd(dx, low, _CMP_LT_OQ);
  const __m256d down = _mm256_sub_pd(dx, length), up = _mm256_add_pd(dx, length);
  return _mm256_blendv_pd(_mm256_blendv_pd(dx, down, above), up, below);
}

CHUTE_AVX2 inline void pack_store(double* out, __m256d v, __m256i perm) {
  _mm256_storeu_pd(out, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm)));
}

}  // namespace

CHUTE_AVX2 std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed) {
  const PackTables& tables = pack_tables();
  const __m256d lx = _mm256_set1_pd(s.separation.lx), ly = _mm256_set1_pd(s.separation.ly);
  const __m256d half_x = _mm256_set1_pd(s.separation.half_lx);
  const __m256d half_y = _mm256_set1_pd(s.separation.half_ly);
  const __m256d low_x = _mm256_set1_pd(s.separation.low_x);
  const __m256d low_y = _mm256_set1_pd(s.separation.low_y);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 0, 0, 0, 0);
  const double* x = s.x;
  std::size_t n = 0, k = first;
  for (; k + 4 <= last; k += 4) {
    // Each candidate's x and y differences in one 128-bit subtraction, z in another, then
    // the four candidates' components transposed into one vector each.
    __m128d xy[4], z[4];
    for (int l = 0; l < 4; ++l) {
      const double* xi = x + s.offsets[2 * (k + l)];
      const double* xj = x + s.offsets[2 * (k + l) + 1];
      xy[l] = _mm_sub_pd(_mm_loadu_pd(xi), _mm_loadu_pd(xj));
      z[l] = _mm_sub_sd(_mm_load_sd(xi + 2), _mm_load_sd(xj + 2));
    }
    const __m256d xy02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(xy[0]), xy[2], 1);
    const __m256d xy13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(xy[1]), xy[3], 1);
    const __m256d dx = image(_mm256_unpacklo_pd(xy02, xy13), lx, half_x, low_x);  // 0 1 2 3
    const __m256d dy = image(_mm256_unpackhi_pd(xy02, xy13), ly, half_y, low_y);
    const __m256d dz = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_unpacklo_pd(z[0], z[1])),
                                            _mm_unpacklo_pd(z[2], z[3]), 1);
    const __m256d rsq = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    // !(rsq >= reach^2): true where unordered, so a NaN counts as touching
    const __m256d touches = _mm256_cmp_pd(rsq, _mm256_loadu_pd(s.reach_sq + k), _CMP_NGE_UQ);
    const unsigned mask = static_cast<unsigned>(_mm256_movemask_pd(touches));

    const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(tables.doubles[mask]));
    pack_store(b.d0 + n, dx, perm);
    pack_store(b.d1 + n, dy, perm);
    pack_store(b.d2 + n, dz, perm);
    pack_store(b.rsq + n, rsq, perm);
    const __m256i ks = _mm256_add_epi32(lane, _mm256_set1_epi32(static_cast<int>(k)));
    const __m256i kperm =
        _mm256_load_si256(reinterpret_cast<const __m256i*>(tables.indices[mask]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(listed + n),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(ks, kperm)));
    n += static_cast<std::size_t>(__builtin_popcount(mask));

    // The four flags as bytes; where one changed (rare), each lane as scan_one does it.
    std::uint32_t was;
    std::memcpy(&was, s.flags.touching + k, 4);
    if (was != tables.flag_bytes[mask])
      for (int l = 0; l < 4; ++l) s.flags.update(k + l, mask >> l & 1);
  }
  for (; k < last; ++k) n = scan_one(s, k, n, b, listed);
  return n;
}

}  // namespace chute::core::avx2

#endif  // CHUTE_BATCH_AVX2
