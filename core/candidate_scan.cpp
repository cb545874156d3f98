// The distance test of core/candidate_scan.hpp for the baseline target, and the choice
// between it and the AVX2 and AVX-512 builds (core/candidate_scan_avx2.cpp,
// core/candidate_scan_avx512.cpp) at run time.
#include "core/candidate_scan.hpp"

namespace chute::core {

namespace generic {
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed) {
  std::size_t n = 0;
  for (std::size_t k = first; k < last; ++k) n = scan_one(s, k, n, b, listed);
  return n;
}
}  // namespace generic

#if !defined(CHUTE_BATCH_AVX2)
namespace avx2 {
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed) {
  return generic::scan_candidates(s, first, last, b, listed);
}
}  // namespace avx2
#endif
#if !defined(CHUTE_BATCH_AVX512)
namespace avx512 {
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed) {
  return generic::scan_candidates(s, first, last, b, listed);
}
}  // namespace avx512
#endif

std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed) {
  static const int width = batch_has_avx512() ? 8 : batch_has_avx2() ? 4 : 1;
  if (width == 8) return avx512::scan_candidates(s, first, last, b, listed);
  return width == 4 ? avx2::scan_candidates(s, first, last, b, listed)
                    : generic::scan_candidates(s, first, last, b, listed);
}

}  // namespace chute::core
