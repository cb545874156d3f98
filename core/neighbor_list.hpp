// Verlet pair list with one cell grid per species.
//
// A single grid sized by the coarse diameter would make every fine particle scan ~alpha^3
// times too many candidates. Instead each species is binned on a grid whose cells match
// its own largest diameter: like pairs use the 27-cell stencil of their own grid, and
// coarse-fine pairs are found from the coarse side by scanning the fine grid over the
// coarse particle's reach. The list holds every pair closer than r_i + r_j + skin, so it
// stays valid until some particle has moved skin/2.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/state.hpp"

namespace chute::core {

struct CandidatePair {
  std::uint32_t i;  // memory indices, i != j; each unordered pair appears once
  std::uint32_t j;
};

// A candidate pair as the engine keeps it, in its canonical orientation (lower id first),
// with what the contact law needs of the pair that does not change while it is listed.
struct PairRecord {
  std::uint32_t i, j;
  double radsum;  // r_i + r_j
  double eta_n;   // beta sqrt(k_n m_eff)
};

// Minimum-image separation along one periodic axis; `low` is -half_length (a hot loop
// negates it once, not per call).
inline double minimum_image(double dx, double length, double half_length, double low) {
  if (dx > half_length) return dx - length;
  if (dx < low) return dx + length;
  return dx;
}
inline double minimum_image(double dx, double length, double half_length) {
  return minimum_image(dx, length, half_length, -half_length);
}

// The separation a - b in the periodic box (minimum image in x and y, open in z), written to
// d; returns |d|^2 = (dx dx + dy dy) + dz dz. Made once per loop, so that the box's lengths
// stay in registers however the loop's stores alias.
struct PeriodicSeparation {
  double lx, ly, half_lx, half_ly;
  double low_x, low_y;  // -half_lx, -half_ly
  explicit PeriodicSeparation(const Box& box)
      : lx(box.lx), ly(box.ly), half_lx(0.5 * box.lx), half_ly(0.5 * box.ly), low_x(-half_lx),
        low_y(-half_ly) {}
  double operator()(const Vec3& a, const Vec3& b, double d[3]) const {
    d[0] = minimum_image(a.x() - b.x(), lx, half_lx, low_x);
    d[1] = minimum_image(a.y() - b.y(), ly, half_ly, low_y);
    d[2] = a.z() - b.z();
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  }
};

// Brings x into [0, length) by at most one period, counting the crossing in `image`;
// returns false if x was more than one period outside. The engine calls it every step, so
// positions are always in their canonical image.
inline bool wrap_once(double& x, double length, std::int32_t& image) {
  if (x >= length) {
    x -= length;
    ++image;
  } else if (x < 0.0) {
    x += length;
    --image;
    if (x >= length) x = 0.0;  // -tiny + length rounded up to length
  }
  return x >= 0.0 && x < length;
}

// Where a rank's particles start along x and y, so that its grids cover only its
// sub-domain and ghost layer instead of the whole box: along a flagged axis, coordinates
// are read from `x0` (`y0`) onward, periodically, and binned without the wrap when the
// particles span little enough of the box that no pair within reach can be closer
// through the wrap than directly; otherwise that axis is binned whole. Which cells the
// particles fall in never changes a pair's distance, which is always the minimum image of
// the stored positions: only how many empty cells a build allocates and visits.
struct BinOrigin {
  bool x = false, y = false;
  double x0 = 0, y0 = 0;  // in [0, lx) and [0, ly)
};

class NeighborList {
 public:
  // Builds the list for the particles as they are now. Frozen-frozen pairs are skipped:
  // they never move, so their force is never needed. Particles from index `owned` on are
  // ghosts (copies owned by another rank): pairs of two ghosts are skipped too, since no
  // force of this rank's particles depends on them. Default: no ghosts, the whole box.
  void build(const Particles& p, const Box& box, double skin, std::size_t owned = SIZE_MAX,
             const BinOrigin& origin = {});

  const std::vector<CandidatePair>& pairs() const { return pairs_; }

  // A memory order that groups particles by fine-grid cell (z, then y, then x), for
  // cache locality.
  std::vector<std::size_t> spatial_order(const Particles& p, const Box& box,
                                         const BinOrigin& origin = {}) const;

 private:
  std::vector<CandidatePair> pairs_;
};

}  // namespace chute::core
