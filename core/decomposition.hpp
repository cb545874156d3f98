// Which rank owns which part of the periodic box: a px x py grid of sub-domains in x and y
// (the pile is open in z, so z is never cut), with cuts placed by cost.
//
// Ownership and ghost membership only decide where a particle's force is computed, never
// its bits (README "Determinism across ranks"), so the cut positions are free to move; they
// move only at neighbour rebuilds, when the engine exchanges particles anyway.
#pragma once

#include <cstdint>
#include <vector>

#include "core/state.hpp"

namespace chute::core {

class Decomposition {
 public:
  // Splits `box` over `ranks` ranks, each sub-domain at least `ghost_width` wide in x and y
  // (a ghost then only ever comes from the next sub-domain over). Throws
  // std::invalid_argument naming the smallest box that fits, if this one does not.
  Decomposition(const Box& box, int ranks, double ghost_width);

  int ranks() const { return px_ * py_; }
  int px() const { return px_; }
  int py() const { return py_; }
  double ghost_width() const { return width_; }

  // The rank whose sub-domain holds position x (wrapped into the box).
  int owner(const Vec3& x) const;
  // True if x lies within `width` (at most ghost_width) of rank r's sub-domain along both x
  // and y (periodically; a little wider than exact, since an extra ghost costs nothing).
  bool near(int r, const Vec3& x, double width) const;

  // The ranks other than r whose sub-domains come within the ghost width of r's (sharing a
  // face, an edge or a corner, periodically), ascending: the only ranks a particle of r's
  // can be a ghost of while it lies in r's sub-domain. Symmetric (s is a neighbour of r
  // exactly when r is one of s), as the neighbour exchanges need. Changes only with the cuts.
  std::vector<int> neighbours(int r) const;

  // Moves the cuts so that each column (x) and row (y) of sub-domains holds about equal
  // cost. `x_cost[b]`, `y_cost[b]`: summed cost of the particles in bin b of bins() equal
  // bins along x and y, over all ranks (so every rank computes the same cuts).
  void balance(const std::vector<std::uint64_t>& x_cost, const std::vector<std::uint64_t>& y_cost);
  int x_bins() const { return x_bins_; }
  int y_bins() const { return y_bins_; }
  int x_bin(double x) const;
  int y_bin(double y) const;

  const std::vector<double>& x_cuts() const { return xcut_; }
  const std::vector<double>& y_cuts() const { return ycut_; }

 private:
  Box box_;
  int px_ = 1, py_ = 1;
  double width_ = 0;
  int x_bins_ = 1, y_bins_ = 1;
  std::vector<double> xcut_, ycut_;  // px+1 and py+1 values from 0 to the box length
};

}  // namespace chute::core
