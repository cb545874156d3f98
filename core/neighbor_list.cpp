#include "core/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace chute::core {

namespace {

// The cell of coordinate ratio q in [0, n): clamped in double before the conversion, so a
// NaN or infinite coordinate (a state the driver's guard is about to refuse) lands in a
// border cell instead of being converted to int, which is undefined behaviour. For finite q
// this is exactly std::clamp(static_cast<int>(q), 0, n - 1).
int cell_of_ratio(double q, int n) {
  if (!(q > 0.0)) return 0;
  if (q >= static_cast<double>(n - 1)) return n - 1;
  return static_cast<int>(q);
}

// Cells along z for an extent of `cells` cell heights, capped so that one particle thrown
// far from the pile cannot make the grid allocate without bound: with fewer, clamped z
// cells every pair within reach is still found (clamping never separates neighbours), the
// candidates only grow. Normal piles stay far below the cap.
int z_cell_count(double cells, std::size_t plane_cells, std::size_t particles) {
  const std::size_t cap =
      std::max<std::size_t>(1, (8 * particles + 65536) / std::max<std::size_t>(1, plane_cells));
  if (!(cells < static_cast<double>(cap))) return static_cast<int>(cap);
  return std::max(1, static_cast<int>(cells) + 1);
}

// One axis of a cell grid: periodic over the whole box length, or (a rank's part of the
// box, BinOrigin) cells of coordinates read from `origin` onward, clamped at both ends.
struct Axis {
  bool periodic = true;
  double origin = 0, length = 1, cell = 1;
  int n = 1;
  // The coordinate the cells are laid over: x itself, or its distance forward from origin
  double coord(double x) const {
    if (periodic) return x;
    const double u = x - origin;
    return u < 0.0 ? u + length : u;
  }
  int of(double x) const { return cell_of_ratio(coord(x) / cell, n); }
};

// The axis over [0, length) with cells of at least min_cell: the whole periodic axis, or,
// if `local` (the particles' coordinates read from `origin` span at most `span`, and a
// pair within reach cannot be nearer through the wrap), only that span.
Axis make_axis(double length, double min_cell, bool local, double origin, double span) {
  Axis a;
  a.length = length;
  if (local) {
    a.periodic = false;
    a.origin = origin;
    // a hair wider than the reach, so that rounding in the coordinates read from the
    // origin can never put a pair within reach more than the scanned cells apart
    a.cell = min_cell * (1.0 + 1e-9);
    a.n = std::max(1, static_cast<int>(span / min_cell) + 1);
  } else {
    a.n = std::max(1, static_cast<int>(length / min_cell));
    a.cell = length / a.n;
  }
  return a;
}

// Along each flagged axis of `origin`: whether the particles may be binned without the
// wrap, and over what span (their largest coordinate read from the origin). Unflagged, or
// spanning so much of the box that a pair within `reach` could be nearer through the wrap
// (its two coordinates read from the origin then differ by more than length - reach): no.
struct LocalSpans {
  bool x = false, y = false;
  double x_span = 0, y_span = 0;
};
LocalSpans local_spans(const Particles& p, const Box& box, const BinOrigin& origin, double reach) {
  LocalSpans out;
  if (p.size() == 0) return out;
  auto span = [&](bool flagged, double start, double length, int c, bool& local, double& extent) {
    if (!flagged) return;
    Axis a;
    a.periodic = false;
    a.origin = start;
    a.length = length;
    double hi = 0;
    for (const auto& x : p.position) hi = std::max(hi, a.coord(x[c]));
    extent = hi;
    local = hi + reach + 1e-9 * length < length;
  };
  span(origin.x, origin.x0, box.lx, 0, out.x, out.x_span);
  span(origin.y, origin.y0, box.ly, 1, out.y, out.y_span);
  return out;
}

// A cell grid over the particles of one species. Periodic in x and y (or a rank's part of
// them, BinOrigin), clamped in z.
struct Grid {
  Axis ax, ay;
  double cell_z = 1;
  int nz = 1;
  double z_min = 0;
  std::vector<std::uint32_t> start;  // size nx*ny*nz + 1
  std::vector<std::uint32_t> items;  // particle indices, grouped by cell

  int cx(double x) const { return ax.of(x); }
  int cy(double y) const { return ay.of(y); }
  int cz(double z) const { return cell_of_ratio((z - z_min) / cell_z, nz); }
  int index(int ix, int iy, int iz) const { return (iz * ay.n + iy) * ax.n + ix; }
};

Grid make_grid(const Particles& p, const Box& box, Species s, double min_cell,
               const BinOrigin& origin, const LocalSpans& spans) {
  Grid g;
  double zlo = std::numeric_limits<double>::max(), zhi = std::numeric_limits<double>::lowest();
  std::size_t count = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.species[k] != s) continue;
    zlo = std::min(zlo, p.position[k].z());
    zhi = std::max(zhi, p.position[k].z());
    ++count;
  }
  if (count == 0) {
    g.start.assign(2, 0);
    return g;
  }
  g.ax = make_axis(box.lx, min_cell, spans.x, origin.x0, spans.x_span);
  g.ay = make_axis(box.ly, min_cell, spans.y, origin.y0, spans.y_span);
  g.cell_z = min_cell;
  g.z_min = zlo;
  g.nz = z_cell_count((zhi - zlo) / min_cell, static_cast<std::size_t>(g.ax.n) * g.ay.n, count);
  const std::size_t ncell = static_cast<std::size_t>(g.ax.n) * g.ay.n * g.nz;
  g.start.assign(ncell + 1, 0);
  std::vector<std::uint32_t> cell_of(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.species[k] != s) continue;
    const auto& x = p.position[k];
    cell_of[k] = g.index(g.cx(x.x()), g.cy(x.y()), g.cz(x.z()));
    ++g.start[cell_of[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(count);
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.species[k] != s) continue;
    g.items[fill[cell_of[k]]++] = static_cast<std::uint32_t>(k);
  }
  return g;
}

// The cells to visit along an axis within `reach` cells of cell i0, as cells from `lo`
// to `hi` read modulo n (periodic: every cell once if the reach wraps around) or clamped
// to the axis (a rank's part of the box).
void cell_range(const Axis& a, int i0, int reach, int& lo, int& hi) {
  if (!a.periodic) {
    lo = std::max(0, i0 - reach);
    hi = std::min(a.n - 1, i0 + reach);
  } else if (2 * reach + 1 >= a.n) {
    lo = 0;
    hi = a.n - 1;
  } else {
    lo = i0 - reach;
    hi = i0 + reach;
  }
}

double max_radius(const Particles& p, Species s) {
  double r = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.species[k] == s) r = std::max(r, p.radius[k]);
  return r;
}

}  // namespace

void NeighborList::build(const Particles& p, const Box& box, double skin, std::size_t owned,
                         const BinOrigin& origin) {
  pairs_.clear();
  const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
  const double rmax[2] = {max_radius(p, Species::fine), max_radius(p, Species::coarse)};
  // the longest reach of any scan below: a particle's radius + a species' largest + skin
  const LocalSpans spans = local_spans(p, box, origin, 2.0 * std::max(rmax[0], rmax[1]) + skin);
  Grid grids[2];
  for (int s = 0; s < 2; ++s)
    grids[s] = make_grid(p, box, static_cast<Species>(s), 2.0 * rmax[s] + skin, origin, spans);

  // Scans grid g around particle i for partners within r_i + r_j + skin; `accept` filters
  // which partners this scan is responsible for, so each pair is recorded exactly once.
  auto scan = [&](std::size_t i, const Grid& g, double reach, auto&& accept,
                  std::vector<CandidatePair>& out) {
    if (g.items.empty()) return;
    const Vec3& xi = p.position[i];
    const int rx = static_cast<int>(std::ceil(reach / g.ax.cell));
    const int ry = static_cast<int>(std::ceil(reach / g.ay.cell));
    const int rz = static_cast<int>(std::ceil(reach / g.cell_z));
    int xlo, xhi, ylo, yhi;
    cell_range(g.ax, g.cx(xi.x()), rx, xlo, xhi);
    cell_range(g.ay, g.cy(xi.y()), ry, ylo, yhi);
    const int iz0 = g.cz(xi.z());
    const int zlo = std::max(0, iz0 - rz), zhi = std::min(g.nz - 1, iz0 + rz);
    const int nx = g.ax.n, ny = g.ay.n;
    for (int iz = zlo; iz <= zhi; ++iz)
      for (int cy = ylo; cy <= yhi; ++cy) {
        const int iy = (cy % ny + ny) % ny;
        for (int cx = xlo; cx <= xhi; ++cx) {
          const int ix = (cx % nx + nx) % nx;
          const int c = g.index(ix, iy, iz);
          for (std::uint32_t q = g.start[c]; q < g.start[c + 1]; ++q) {
            const std::uint32_t j = g.items[q];
            if (!accept(j)) continue;
            if (p.frozen[i] && p.frozen[j]) continue;
            const Vec3& xj = p.position[j];
            const double dx = minimum_image(xi.x() - xj.x(), box.lx, half_lx);
            const double dy = minimum_image(xi.y() - xj.y(), box.ly, half_ly);
            const double dz = xi.z() - xj.z();
            const double cut = p.radius[i] + p.radius[j] + skin;
            if (dx * dx + dy * dy + dz * dz < cut * cut)
              out.push_back({static_cast<std::uint32_t>(i), j});
          }
        }
      }
  };

  // Each thread collects the pairs of a contiguous range of particles; concatenating the
  // ranges in thread order gives the same list as a serial scan.
  const std::size_t n = p.size();
  const int threads = n > 4096 ? omp_get_max_threads() : 1;
  std::vector<std::vector<CandidatePair>> found(threads);
#pragma omp parallel num_threads(threads)
  {
    // each thread's own vector until the end: their headers side by side in `found` would
    // share a cache line that every push_back writes
    std::vector<CandidatePair> out;
#pragma omp for schedule(static) nowait
    for (std::size_t i = 0; i < n; ++i) {
      const int s = static_cast<int>(p.species[i]);
      // like pairs: each recorded from its lower memory index (from a ghost, every partner
      // of higher index is a ghost too)
      if (i < owned)
        scan(
            i, grids[s], p.radius[i] + rmax[s] + skin, [&](std::uint32_t j) { return j > i; },
            out);
      // unlike pairs: recorded from the coarse side, scanning the fine grid
      if (p.species[i] == Species::coarse)
        scan(
            i, grids[0], p.radius[i] + rmax[0] + skin,
            [&](std::uint32_t j) { return i < owned || j < owned; }, out);
    }
    found[static_cast<std::size_t>(omp_get_thread_num())] = std::move(out);
  }
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  pairs_.reserve(total);
  for (const auto& f : found) pairs_.insert(pairs_.end(), f.begin(), f.end());
}

std::vector<std::size_t> NeighborList::spatial_order(const Particles& p, const Box& box,
                                                     const BinOrigin& origin) const {
  // Bin everything on a grid of about one fine diameter and order by cell (counting sort);
  // a rank's particles only over their part of the box (any order is correct: no wrap test
  // is needed).
  const double cell = 1.0;
  const LocalSpans spans = local_spans(p, box, origin, 0.0);
  const Axis ax = make_axis(box.lx, cell, spans.x, origin.x0, spans.x_span);
  const Axis ay = make_axis(box.ly, cell, spans.y, origin.y0, spans.y_span);
  double zlo = std::numeric_limits<double>::max(), zhi = std::numeric_limits<double>::lowest();
  for (const auto& x : p.position) {
    zlo = std::min(zlo, x.z());
    zhi = std::max(zhi, x.z());
  }
  const int nx = ax.n, ny = ay.n;
  const int nz =
      p.size() ? z_cell_count((zhi - zlo) / cell, static_cast<std::size_t>(nx) * ny, p.size()) : 1;
  const std::size_t ncell = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<std::uint32_t> cell_of(p.size());
  std::vector<std::size_t> start(ncell + 1, 0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto& x = p.position[k];
    const int ix = ax.periodic ? cell_of_ratio(x.x() / box.lx * nx, nx) : ax.of(x.x());
    const int iy = ay.periodic ? cell_of_ratio(x.y() / box.ly * ny, ny) : ay.of(x.y());
    const int iz = cell_of_ratio((x.z() - zlo) / cell, nz);
    cell_of[k] = static_cast<std::uint32_t>((iz * ny + iy) * nx + ix);
    ++start[cell_of[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<std::size_t> order(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) order[start[cell_of[k]]++] = k;
  return order;
}

}  // namespace chute::core
