#include "core/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace chute::core {

namespace {

// Periodic distance from coordinate v to the interval [lo, hi) on a circle of length L.
double distance_to(double v, double lo, double hi, double length) {
  if (v >= lo && v < hi) return 0.0;
  double left = lo - v, right = v - hi;
  if (left < 0) left += length;
  if (right < 0) right += length;
  return std::min(left, right);
}

// Cuts between `parts` groups of equal cost over `bins` bins of width `bin`, each group at
// least `min_bins` bins wide. Falls back to equal widths when there is no cost at all.
std::vector<double> place_cuts(const std::vector<std::uint64_t>& cost, int parts, int min_bins,
                               double bin, double length) {
  const int bins = static_cast<int>(cost.size());
  std::vector<double> cut(parts + 1);
  cut[0] = 0.0;
  cut[parts] = length;
  std::uint64_t total = 0;
  for (auto c : cost) total += c;
  int at = 0;
  std::uint64_t acc = 0;
  for (int k = 1; k < parts; ++k) {
    // first bin edge whose prefix reaches k/parts of the total, within the width limits
    const int lo = at + min_bins, hi = bins - (parts - k) * min_bins;
    int edge = lo;
    if (total > 0) {
      const long double target = static_cast<long double>(total) * k / parts;
      std::uint64_t prefix = acc;
      int e = at;
      while (e < hi && static_cast<long double>(prefix) < target) prefix += cost[e++];
      edge = std::clamp(e, lo, hi);
    } else {
      edge = std::clamp(bins * k / parts, lo, hi);
    }
    for (int b = at; b < edge; ++b) acc += cost[b];
    at = edge;
    cut[k] = edge == bins ? length : edge * bin;
  }
  return cut;
}

// The parts k of `cut` whose interval comes within `reach` of part i's on a circle of
// length `length` (i itself included). Usually i - 1, i, i + 1; more only if the cuts ever
// left a part narrower than the ghost width.
std::vector<int> parts_within(const std::vector<double>& cut, int i, double reach,
                              double length) {
  const int n = static_cast<int>(cut.size()) - 1;
  std::vector<int> out;
  for (int k = 0; k < n; ++k) {
    if (k == i) {
      out.push_back(k);
      continue;
    }
    // gap from i's end to k's start and from k's end to i's start, each read forward
    double ahead = cut[k] - cut[i + 1], behind = cut[i] - cut[k + 1];
    if (ahead < 0) ahead += length;
    if (behind < 0) behind += length;
    if (std::min(ahead, behind) < reach) out.push_back(k);
  }
  return out;
}

}  // namespace

Decomposition::Decomposition(const Box& box, int ranks, double ghost_width)
    : box_(box), width_(ghost_width) {
  if (ranks < 1) throw std::invalid_argument("need at least one rank");
  // Of the grids px x py = ranks whose sub-domains are at least ghost_width wide, the one
  // with the squarest sub-domains (the least halo per owned volume).
  double best = -1;
  for (int px = 1; px <= ranks; ++px) {
    if (ranks % px != 0) continue;
    const int py = ranks / px;
    const double wx = box.lx / px, wy = box.ly / py;
    if (px > 1 && wx < ghost_width) continue;
    if (py > 1 && wy < ghost_width) continue;
    const double shape = std::min(wx, wy) / std::max(wx, wy);
    if (shape > best) {
      best = shape;
      px_ = px;
      py_ = py;
    }
  }
  if (best < 0) {
    // smallest box for the most even factorisation
    int px = 1;
    for (int f = 1; f * f <= ranks; ++f)
      if (ranks % f == 0) px = ranks / f;
    const int py = ranks / px;
    std::ostringstream msg;
    msg << "the box " << box.lx << " x " << box.ly << " is too small for " << ranks
        << " ranks: each sub-domain must be at least the ghost width " << ghost_width
        << " (largest contact range + skin) across, so " << ranks << " ranks need a box of at least "
        << ranks * ghost_width << " along x or y";
    if (py > 1) msg << ", or " << px * ghost_width << " x " << py * ghost_width;
    msg << "; use fewer ranks or a larger box";
    throw std::invalid_argument(msg.str());
  }
  // Bins of about a quarter diameter; at least one ghost width per part stays possible.
  x_bins_ = std::max(px_, static_cast<int>(box.lx / 0.25));
  y_bins_ = std::max(py_, static_cast<int>(box.ly / 0.25));
  xcut_ = place_cuts(std::vector<std::uint64_t>(x_bins_, 0), px_, 0, box.lx / x_bins_, box.lx);
  ycut_ = place_cuts(std::vector<std::uint64_t>(y_bins_, 0), py_, 0, box.ly / y_bins_, box.ly);
}

int Decomposition::x_bin(double x) const {
  return std::clamp(static_cast<int>(x / box_.lx * x_bins_), 0, x_bins_ - 1);
}
int Decomposition::y_bin(double y) const {
  return std::clamp(static_cast<int>(y / box_.ly * y_bins_), 0, y_bins_ - 1);
}

void Decomposition::balance(const std::vector<std::uint64_t>& x_cost,
                            const std::vector<std::uint64_t>& y_cost) {
  const double bx = box_.lx / x_bins_, by = box_.ly / y_bins_;
  const int min_x = px_ > 1 ? static_cast<int>(std::ceil(width_ / bx)) : 0;
  const int min_y = py_ > 1 ? static_cast<int>(std::ceil(width_ / by)) : 0;
  // the constructor checked that the box fits px (py) parts of ghost_width; whole bins may
  // need one more bin each: fall back to equal cuts then
  if (min_x * px_ <= x_bins_) xcut_ = place_cuts(x_cost, px_, min_x, bx, box_.lx);
  if (min_y * py_ <= y_bins_) ycut_ = place_cuts(y_cost, py_, min_y, by, box_.ly);
}

int Decomposition::owner(const Vec3& x) const {
  auto part = [](const std::vector<double>& cut, double v) {
    const int n = static_cast<int>(cut.size()) - 1;
    const int k = static_cast<int>(std::upper_bound(cut.begin(), cut.end(), v) - cut.begin()) - 1;
    return std::clamp(k, 0, n - 1);
  };
  return part(ycut_, x.y()) * px_ + part(xcut_, x.x());
}

std::vector<int> Decomposition::neighbours(int r) const {
  const int ix = r % px_, iy = r / px_;
  // Wider than near()'s margin, so that near(s, x, w) for some x in r's sub-domain and
  // w <= ghost_width always makes s a neighbour; an extra neighbour only costs an empty
  // message.
  const double reach = width_ * (1.0 + 1e-6) + 1e-6;
  std::vector<int> out;
  for (int y : parts_within(ycut_, iy, reach, box_.ly))
    for (int x : parts_within(xcut_, ix, reach, box_.lx))
      if (y * px_ + x != r) out.push_back(y * px_ + x);
  std::sort(out.begin(), out.end());
  return out;
}

bool Decomposition::near(int r, const Vec3& x, double width) const {
  const int ix = r % px_, iy = r / px_;
  // a relative margin covers the rounding of the distances computed here
  const double reach = width * (1.0 + 1e-9) + 1e-9;
  return distance_to(x.x(), xcut_[ix], xcut_[ix + 1], box_.lx) < reach &&
         distance_to(x.y(), ycut_[iy], ycut_[iy + 1], box_.ly) < reach;
}

}  // namespace chute::core
