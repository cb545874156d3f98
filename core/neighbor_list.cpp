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

// A cell grid over the particles of one species. Periodic in x and y, clamped in z.
struct Grid {
  double cell_x = 1, cell_y = 1, cell_z = 1;
  int nx = 1, ny = 1, nz = 1;
  double z_min = 0;
  std::vector<std::uint32_t> start;  // size nx*ny*nz + 1
  std::vector<std::uint32_t> items;  // particle indices, grouped by cell

  int cx(double x) const { return cell_of_ratio(x / cell_x, nx); }
  int cy(double y) const { return cell_of_ratio(y / cell_y, ny); }
  int cz(double z) const { return cell_of_ratio((z - z_min) / cell_z, nz); }
  int index(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
};

Grid make_grid(const Particles& p, const Box& box, Species s, double min_cell) {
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
  g.nx = std::max(1, static_cast<int>(box.lx / min_cell));
  g.ny = std::max(1, static_cast<int>(box.ly / min_cell));
  g.cell_x = box.lx / g.nx;
  g.cell_y = box.ly / g.ny;
  g.cell_z = min_cell;
  g.z_min = zlo;
  g.nz = z_cell_count((zhi - zlo) / min_cell, static_cast<std::size_t>(g.nx) * g.ny, count);
  const std::size_t ncell = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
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

// Cell offsets to visit along a periodic axis: all cells once if the reach wraps around.
void periodic_range(int reach, int n, int& lo, int& hi) {
  if (2 * reach + 1 >= n) {
    lo = 0;
    hi = n - 1;  // absolute cells, handled by the caller's wrap (offset from 0)
  } else {
    lo = -reach;
    hi = reach;
  }
}

double max_radius(const Particles& p, Species s) {
  double r = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.species[k] == s) r = std::max(r, p.radius[k]);
  return r;
}

}  // namespace

void NeighborList::build(const Particles& p, const Box& box, double skin, std::size_t owned) {
  pairs_.clear();
  const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
  const double rmax[2] = {max_radius(p, Species::fine), max_radius(p, Species::coarse)};
  Grid grids[2];
  for (int s = 0; s < 2; ++s)
    grids[s] = make_grid(p, box, static_cast<Species>(s), 2.0 * rmax[s] + skin);

  // Scans grid g around particle i for partners within r_i + r_j + skin; `accept` filters
  // which partners this scan is responsible for, so each pair is recorded exactly once.
  auto scan = [&](std::size_t i, const Grid& g, double reach, auto&& accept,
                  std::vector<CandidatePair>& out) {
    if (g.items.empty()) return;
    const Vec3& xi = p.position[i];
    const int rx = static_cast<int>(std::ceil(reach / g.cell_x));
    const int ry = static_cast<int>(std::ceil(reach / g.cell_y));
    const int rz = static_cast<int>(std::ceil(reach / g.cell_z));
    int xlo, xhi, ylo, yhi;
    periodic_range(rx, g.nx, xlo, xhi);
    periodic_range(ry, g.ny, ylo, yhi);
    const bool all_x = 2 * rx + 1 >= g.nx, all_y = 2 * ry + 1 >= g.ny;
    const int ix0 = all_x ? 0 : g.cx(xi.x()), iy0 = all_y ? 0 : g.cy(xi.y());
    const int iz0 = g.cz(xi.z());
    const int zlo = std::max(0, iz0 - rz), zhi = std::min(g.nz - 1, iz0 + rz);
    for (int iz = zlo; iz <= zhi; ++iz)
      for (int oy = ylo; oy <= yhi; ++oy) {
        const int iy = ((iy0 + oy) % g.ny + g.ny) % g.ny;
        for (int ox = xlo; ox <= xhi; ++ox) {
          const int ix = ((ix0 + ox) % g.nx + g.nx) % g.nx;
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

std::vector<std::size_t> NeighborList::spatial_order(const Particles& p, const Box& box) const {
  // Bin everything on a grid of about one fine diameter and order by cell (counting sort).
  const double cell = 1.0;
  const int nx = std::max(1, static_cast<int>(box.lx / cell));
  const int ny = std::max(1, static_cast<int>(box.ly / cell));
  double zlo = std::numeric_limits<double>::max(), zhi = std::numeric_limits<double>::lowest();
  for (const auto& x : p.position) {
    zlo = std::min(zlo, x.z());
    zhi = std::max(zhi, x.z());
  }
  const int nz =
      p.size() ? z_cell_count((zhi - zlo) / cell, static_cast<std::size_t>(nx) * ny, p.size()) : 1;
  const std::size_t ncell = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<std::uint32_t> cell_of(p.size());
  std::vector<std::size_t> start(ncell + 1, 0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto& x = p.position[k];
    const int ix = cell_of_ratio(x.x() / box.lx * nx, nx);
    const int iy = cell_of_ratio(x.y() / box.ly * ny, ny);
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
