#include "experiments/rdf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace chute::experiments {

double slab_pair_cdf(double rho, double l, double area) {
  constexpr double pi = std::numbers::pi;
  if (rho <= 0.0) return 0.0;
  if (rho <= l) {
    return 4.0 * pi * (l * rho * rho * rho / 3.0 - rho * rho * rho * rho / 8.0) / (area * l * l);
  }
  return 5.0 * pi * l * l / (6.0 * area) + pi * (rho * rho - l * l) / area;
}

namespace {

// Minimum-image separation, periodic in x and y only.
double separation(const core::Vec3& a, const core::Vec3& b, const core::Box& box) {
  double dx = a.x() - b.x();
  double dy = a.y() - b.y();
  dx -= box.lx * std::round(dx / box.lx);
  dy -= box.ly * std::round(dy / box.ly);
  const double dz = a.z() - b.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void count_pair(double r, double r_max, double width, std::vector<double>& hist) {
  if (r >= r_max) return;
  const auto k = static_cast<std::size_t>(r / width);
  if (k < hist.size()) hist[k] += 1.0;
}

void all_pairs(const std::vector<core::Vec3>& x, const core::Box& box, double r_max, double width,
               std::vector<double>& hist) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      count_pair(separation(x[i], x[j], box), r_max, width, hist);
    }
  }
}

// Cells of side >= r_max; each unordered pair of cells (including a cell with itself) is
// visited once by scanning the 13 "forward" neighbours. Periodic dimensions with fewer
// than three cells would see a neighbour twice, so the caller falls back to all pairs.
void cell_pairs(const std::vector<core::Vec3>& x, const core::Box& box, double z_lo, double z_hi,
                double r_max, double width, std::vector<double>& hist) {
  const int nx = static_cast<int>(std::floor(box.lx / r_max));
  const int ny = static_cast<int>(std::floor(box.ly / r_max));
  const int nz = std::max(1, static_cast<int>(std::floor((z_hi - z_lo) / r_max)));
  const double cz = (z_hi - z_lo) / nz;
  auto index = [&](int ix, int iy, int iz) { return (iz * ny + iy) * nx + ix; };
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(nx) * ny * nz);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int ix = std::clamp(static_cast<int>(x[i].x() / box.lx * nx), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(x[i].y() / box.ly * ny), 0, ny - 1);
    const int iz = cz > 0.0 ? std::clamp(static_cast<int>((x[i].z() - z_lo) / cz), 0, nz - 1) : 0;
    cells[index(ix, iy, iz)].push_back(i);
  }
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const auto& a = cells[index(ix, iy, iz)];
        for (std::size_t p = 0; p < a.size(); ++p) {
          for (std::size_t q = p + 1; q < a.size(); ++q) {
            count_pair(separation(x[a[p]], x[a[q]], box), r_max, width, hist);
          }
        }
        // Forward half of the 26 neighbours: (dz > 0) or (dz == 0, dy > 0) or
        // (dz == 0, dy == 0, dx > 0).
        for (int dz = 0; dz <= 1; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0))) continue;
              const int jz = iz + dz;
              if (jz >= nz) continue;
              const int jx = (ix + dx + nx) % nx;
              const int jy = (iy + dy + ny) % ny;
              const auto& b = cells[index(jx, jy, jz)];
              for (std::size_t i : a) {
                for (std::size_t j : b) count_pair(separation(x[i], x[j], box), r_max, width, hist);
              }
            }
          }
        }
      }
    }
  }
}

}  // namespace

Rdf radial_distribution(const core::Particles& p, const core::Box& box, const RdfOptions& o) {
  if (!(o.bin_width > 0.0)) throw std::invalid_argument("radial_distribution: bin width <= 0");
  const double r_cap = 0.5 * std::min(box.lx, box.ly);
  const double wanted = o.r_max > 0.0 ? o.r_max : 4.0 * (1.0 + o.alpha);
  const double r_max = std::min(wanted, r_cap);

  std::vector<core::Vec3> x;
  for (std::size_t i : id_order(p)) {
    if (p.species[i] != o.species) continue;
    if (p.frozen[i] != 0 && !o.include_frozen) continue;
    x.push_back(p.position[i]);
  }

  Rdf out;
  out.bin_width = o.bin_width;
  out.alpha = o.alpha;
  out.particles = x.size();
  const auto bins = static_cast<std::size_t>(std::floor(r_max / o.bin_width + 1e-9));
  out.pair_count.assign(bins, 0.0);
  double z_lo = 0.0, z_hi = 0.0;
  if (!x.empty()) {
    z_lo = z_hi = x[0].z();
    for (const auto& xi : x) {
      z_lo = std::min(z_lo, xi.z());
      z_hi = std::max(z_hi, xi.z());
    }
  }
  out.slab_thickness = z_hi - z_lo;

  const int nx = static_cast<int>(std::floor(box.lx / r_max));
  const int ny = static_cast<int>(std::floor(box.ly / r_max));
  if (o.use_cells && nx >= 3 && ny >= 3) {
    cell_pairs(x, box, z_lo, z_hi, r_max, o.bin_width, out.pair_count);
  } else {
    all_pairs(x, box, r_max, o.bin_width, out.pair_count);
  }

  const double n = static_cast<double>(x.size());
  const double pairs = 0.5 * n * (n - 1.0);
  const double area = box.lx * box.ly;
  out.ideal_count.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k) {
    const double a = static_cast<double>(k) * o.bin_width;
    const double b = static_cast<double>(k + 1) * o.bin_width;
    out.r.push_back(0.5 * (a + b));
    out.r_normalized.push_back(out.r.back() / (1.0 + o.alpha));
    out.ideal_count[k] = pairs * (slab_pair_cdf(b, out.slab_thickness, area) -
                                  slab_pair_cdf(a, out.slab_thickness, area));
    out.g.push_back(out.ideal_count[k] > 0.0 ? out.pair_count[k] / out.ideal_count[k] : kNaN);
  }
  return out;
}

}  // namespace chute::experiments
