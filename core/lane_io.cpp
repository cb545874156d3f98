// The lane copies of core/lane_io.hpp for the baseline target, and the choice between them
// and the AVX2 and AVX-512 builds (core/lane_io_avx2.cpp, core/lane_io_avx512.cpp) at run
// time.
#include "core/lane_io.hpp"

namespace chute::core {

namespace generic {
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b) {
  for (std::size_t m = 0; m < n; ++m) fill_lane(io, listed, m, b);
}

void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b) {
  for (std::size_t m = 0; m < n; ++m) drain_lane(io, listed, m, b);
}
}  // namespace generic

#if !defined(CHUTE_BATCH_AVX2)
namespace avx2 {
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b) {
  generic::fill_lanes(io, listed, n, b);
}
void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b) {
  generic::drain_lanes(io, listed, n, b);
}
}  // namespace avx2
#endif

#if !defined(CHUTE_BATCH_AVX512)
namespace avx512 {
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b) {
  avx2::fill_lanes(io, listed, n, b);
}
}  // namespace avx512
#endif

void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b) {
  static const int width = batch_has_avx512() ? 8 : batch_has_avx2() ? 4 : 1;
  if (width == 8) return avx512::fill_lanes(io, listed, n, b);
  width == 4 ? avx2::fill_lanes(io, listed, n, b) : generic::fill_lanes(io, listed, n, b);
}

void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b) {
  static const bool wide = batch_has_avx2();
  wide ? avx2::drain_lanes(io, listed, n, b) : generic::drain_lanes(io, listed, n, b);
}

}  // namespace chute::core
