// g_cc(r): the slab normalization, a lattice's peaks, uniform points, cells vs all pairs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "experiments/rdf.hpp"

using namespace chute;
using namespace chute::experiments;

namespace {

double hash_unit(std::uint64_t k) {  // splitmix64 -> [0, 1)
  std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void add(core::Particles& p, core::Species s, double r, const core::Vec3& x, bool frozen = false) {
  p.add(p.size() + 1, s, frozen, r, core::sphere_mass(r), x);
}

}  // namespace

TEST_CASE("the slab pair distribution is a normalized CDF", "[observables][rdf]") {
  const double l = 6.0, area = 400.0;
  // Continuous at rho = L, increasing.
  CHECK(slab_pair_cdf(l * (1 - 1e-12), l, area) == Approx(slab_pair_cdf(l, l, area)));
  CHECK(slab_pair_cdf(l * (1 + 1e-12), l, area) == Approx(slab_pair_cdf(l, l, area)));
  double prev = 0.0;
  for (double r = 0.25; r < 10.0; r += 0.25) {
    CHECK(slab_pair_cdf(r, l, area) > prev);
    prev = slab_pair_cdf(r, l, area);
  }
  // Small rho: the bulk result 4 pi rho^3 / (3 V), V = A L.
  CHECK(slab_pair_cdf(1e-3, l, area) ==
        Approx(4.0 / 3.0 * std::numbers::pi * 1e-9 / (area * l)).epsilon(1e-3));
  // A monolayer (L = 0) is two-dimensional: pi rho^2 / A.
  CHECK(slab_pair_cdf(2.0, 0.0, area) == Approx(std::numbers::pi * 4.0 / area));
  // Monte Carlo check of the slab formula: fraction of random pairs closer than rho.
  const double lx = 20.0, ly = 20.0, rho = 5.0;
  int close = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    double dx = (hash_unit(6 * i) - hash_unit(6 * i + 1)) * lx;
    double dy = (hash_unit(6 * i + 2) - hash_unit(6 * i + 3)) * ly;
    const double dz = (hash_unit(6 * i + 4) - hash_unit(6 * i + 5)) * l;
    dx -= lx * std::round(dx / lx);
    dy -= ly * std::round(dy / ly);
    if (dx * dx + dy * dy + dz * dz < rho * rho) ++close;
  }
  const double p = slab_pair_cdf(rho, l, lx * ly);
  CHECK(static_cast<double>(close) / n == Approx(p).margin(4.0 * std::sqrt(p / n)));
}

TEST_CASE("g_cc of a simple-cubic lattice peaks at its spacing", "[observables][rdf]") {
  // Coarse spacing, inside a shell (not on a shell edge, where rounding would split the
  // lattice's exact distances between two shells).
  const double a = 3.05;
  const int m = 8, layers = 5;
  const core::Box box{m * a, m * a};
  core::Particles p;
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i)
        add(p, core::Species::coarse, 1.4, {(i + 0.5) * a, (j + 0.5) * a, 2.0 + k * a});
    }
  }
  // Fines and the frozen base are not coarse pairs of the pile.
  for (int i = 0; i < 50; ++i) add(p, core::Species::fine, 0.5, {0.3 * i, 1.0, 5.0});
  add(p, core::Species::coarse, 1.4, {1.0, 1.0, 0.0}, true);

  RdfOptions o;
  o.bin_width = 0.1;
  o.alpha = 2.0;
  o.r_max = 8.0;  // three cells across the box: the cell-list path
  const Rdf g = radial_distribution(p, box, o);
  CHECK(g.particles == static_cast<std::size_t>(m * m * layers));
  CHECK(g.slab_thickness == Approx((layers - 1) * a));
  CHECK(g.r.size() == 80);
  std::size_t peak = 0;
  for (std::size_t k = 0; k < g.g.size(); ++k) {
    if (g.g[k] > g.g[peak]) peak = k;
  }
  CHECK(std::abs(g.r[peak] - a) <= o.bin_width);
  // Exact neighbour count at r = a: 4 in-plane per particle (halved) plus the stacking.
  const auto shell = static_cast<std::size_t>(a / o.bin_width);
  const double expected = m * m * layers * 4 / 2.0 + m * m * (layers - 1);
  CHECK(g.pair_count[shell] == expected);
  // The next shells: sqrt 2 a (in-plane and out-of-plane diagonals), nothing in between.
  CHECK(g.pair_count[static_cast<std::size_t>(std::sqrt(2.0) * a / o.bin_width)] > 0.0);
  CHECK(g.pair_count[static_cast<std::size_t>(1.2 * a / o.bin_width)] == 0.0);
  CHECK(g.r_normalized[shell] == Approx(g.r[shell] / 3.0));  // (1 + alpha) d = 3

  // Cell lists (r_max = 8: three cells across) count the same pairs as all pairs.
  RdfOptions cells = o, brute = o;
  cells.r_max = brute.r_max = 8.0;
  brute.use_cells = false;
  CHECK(radial_distribution(p, box, brute).pair_count ==
        radial_distribution(p, box, cells).pair_count);
}

TEST_CASE("g_cc of uniform points in the slab is one", "[observables][rdf]") {
  const core::Box box{30.0, 24.0};
  const double thickness = 12.0;
  core::Particles p;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    add(p, core::Species::coarse, 1.0,
        {hash_unit(3 * i) * box.lx, hash_unit(3 * i + 1) * box.ly,
         3.0 + hash_unit(3 * i + 2) * thickness});
  }
  RdfOptions o;
  o.bin_width = 0.5;
  o.r_max = 100.0;  // capped at min(lx, ly)/2 = 12: shells beyond the slab thickness too
  const Rdf g = radial_distribution(p, box, o);
  CHECK(g.r.size() == 24);
  RdfOptions short_range;
  short_range.bin_width = 0.5;
  CHECK(radial_distribution(p, box, short_range).r.size() == 16);  // 4 (1 + alpha), alpha = 1
  CHECK(g.slab_thickness == Approx(thickness).margin(0.05));
  // Every shell from r = 2 (enough pairs for ~3% noise) to r_max, including r > L.
  double sum = 0.0, total_pairs = 0.0, total_ideal = 0.0;
  int shells = 0;
  for (std::size_t k = 4; k < g.g.size(); ++k) {
    CHECK(g.g[k] == Approx(1.0).margin(0.06));
    sum += g.g[k];
    total_pairs += g.pair_count[k];
    total_ideal += g.ideal_count[k];
    ++shells;
  }
  CHECK(sum / shells == Approx(1.0).margin(0.01));
  CHECK(total_pairs / total_ideal == Approx(1.0).margin(0.01));

  // Cell lists (r_max = 8: three cells across) count the same pairs as all pairs.
  RdfOptions cells = o, brute = o;
  cells.r_max = brute.r_max = 8.0;
  brute.use_cells = false;
  CHECK(radial_distribution(p, box, brute).pair_count ==
        radial_distribution(p, box, cells).pair_count);
}
