#include "experiments/chute_pile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/rng.hpp"

namespace chute::experiments {

using core::Purpose;
using core::Species;
using core::Vec3;

namespace {

constexpr double kPi = std::numbers::pi;

double draw_diameter(const PileSpec& s, double mean, std::uint64_t id) {
  return core::uniform(mean * (1.0 - s.size_spread), mean * (1.0 + s.size_spread), s.seed, id,
                       Purpose::radius);
}

// Minimum-image distance in the periodic xy plane.
double xy_distance(const Vec3& a, const Vec3& b, double lx, double ly) {
  double dx = std::fabs(a.x() - b.x()), dy = std::fabs(a.y() - b.y());
  dx = std::min(dx, lx - dx);
  dy = std::min(dy, ly - dy);
  return std::sqrt(dx * dx + dy * dy);
}

// The base: fines of mean diameter D on a monolayer, by default a strongly jittered
// hexagonal one (gaps smaller than a fine, so nothing falls through), or a flat hexagonal or
// square lattice of spacing D, plus frozen coarse spheres centred at z = 0, placed at
// random without overlapping each other until they cover the requested share of the area.
// With D = 1 and the jittered layout every draw and position is what it was before these
// options existed (the golden digests hold it).
void add_base(const PileSpec& s, core::State& st, std::uint64_t& next_id, double& base_top) {
  const double lx = s.length, ly = s.width;
  std::vector<Vec3> coarse_xyz;
  std::vector<double> coarse_r;
  const double target_area = s.base_coarse_coverage * lx * ly;
  double area = 0.0;
  // Candidate ids for the base coarse are drawn from a separate counter space so their
  // values do not depend on how many fines the base has.
  for (std::uint64_t attempt = 0; area < target_area && attempt < 100000; ++attempt) {
    const double d = core::uniform(s.alpha * (1.0 - s.size_spread), s.alpha * (1.0 + s.size_spread),
                                   s.seed, attempt, Purpose::base_coarse_radius);
    const double r = 0.5 * d;
    const Vec3 x(core::uniform(0, lx, s.seed, attempt, Purpose::base_coarse_position, 0),
                 core::uniform(0, ly, s.seed, attempt, Purpose::base_coarse_position, 1), 0.0);
    bool free = true;
    for (std::size_t k = 0; k < coarse_xyz.size() && free; ++k)
      free = xy_distance(x, coarse_xyz[k], lx, ly) >= r + coarse_r[k];
    if (!free) continue;
    coarse_xyz.push_back(x);
    coarse_r.push_back(r);
    area += kPi * r * r;
  }

  const double D = s.base_diameter;
  const bool square = s.base_layout == BaseLayout::square;
  const bool jitter = s.base_layout == BaseLayout::jittered;
  const int nx = std::max(1, static_cast<int>(std::lround(lx / D)));
  int ny = std::max(2, static_cast<int>(std::lround(ly / (square ? D : D * std::sqrt(3.0) / 2.0))));
  if (ny % 2 && !square) ++ny;  // an even row count keeps the hexagonal pattern periodic in y
  const double ax = lx / nx, ay = ly / ny;
  base_top = 0.0;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const std::uint64_t id = next_id;
      const double r = 0.5 * draw_diameter(s, D, id);
      // Jitter of a good fraction of D in every direction: a flow over a regular monolayer
      // slips along it; heights varying by +-0.35 D make the base rough on the scale of a
      // base particle, so the flowing layer sticks to it (no-slip, as on a jammed packing).
      // The lattices are that regular monolayer, for a study of the base's structure.
      double x = (ix + (square ? 0.0 : 0.5 * (iy % 2))) * ax +
                 (jitter ? D * core::uniform(-0.15, 0.15, s.seed, id, Purpose::base_position, 0)
                         : 0.0);
      double y = iy * ay +
                 (jitter ? D * core::uniform(-0.15, 0.15, s.seed, id, Purpose::base_position, 1)
                         : 0.0);
      const double z =
          r + (jitter ? D * core::uniform(-0.35, 0.35, s.seed, id, Purpose::base_position, 2)
                      : 0.0);
      x = std::fmod(x + lx, lx);
      y = std::fmod(y + ly, ly);
      const Vec3 pos(x, y, z);
      bool covered = false;  // fines under a coarse sphere are left out
      for (std::size_t k = 0; k < coarse_xyz.size() && !covered; ++k)
        covered = xy_distance(pos, coarse_xyz[k], lx, ly) < coarse_r[k];
      if (covered) continue;
      st.particles.add(next_id++, Species::fine, true, r, core::sphere_mass(r), pos);
      base_top = std::max(base_top, z + r);
    }
  for (std::size_t k = 0; k < coarse_xyz.size(); ++k) {
    const double r = coarse_r[k];
    st.particles.add(next_id++, Species::coarse, true, r, core::sphere_mass(r), coarse_xyz[k]);
    base_top = std::max(base_top, r);
  }
}

// A block of `count` spheres on a loose simple-cubic lattice whose spacing clears the
// largest diameter, so the block starts without overlaps and compacts while settling.
// Sites of the last, partial layer are chosen at random.
double add_block(const PileSpec& s, core::State& st, std::uint64_t& next_id, std::uint64_t count,
                 Species species, double mean_d, double z_floor) {
  if (count == 0) return z_floor;
  const double spacing = mean_d * (1.0 + s.size_spread) * 1.05;
  const int nx = std::max(1, static_cast<int>(s.length / spacing));
  const int ny = std::max(1, static_cast<int>(s.width / spacing));
  const double ax = s.length / nx, ay = s.width / ny;
  const std::uint64_t per_layer = static_cast<std::uint64_t>(nx) * ny;
  const std::uint64_t layers = (count + per_layer - 1) / per_layer;
  const std::uint64_t last = count - (layers - 1) * per_layer;
  // which sites of the last layer are used: the `last` smallest keys
  std::vector<std::pair<std::uint64_t, std::uint64_t>> keys;
  for (std::uint64_t q = 0; q < per_layer; ++q)
    keys.push_back(
        {core::random_bits(s.seed, q, Purpose::block_order, static_cast<std::uint64_t>(species)),
         q});
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint8_t> used(per_layer, 0);
  for (std::uint64_t q = 0; q < last; ++q) used[keys[q].second] = 1;

  const double jitter = 0.4 * (spacing - mean_d * (1.0 + s.size_spread));
  double top = z_floor;
  for (std::uint64_t layer = 0; layer < layers; ++layer)
    for (std::uint64_t q = 0; q < per_layer; ++q) {
      if (layer + 1 == layers && !used[q]) continue;
      const std::uint64_t id = next_id++;
      const double r = 0.5 * draw_diameter(s, mean_d, id);
      const double x = (static_cast<double>(q % nx) + 0.5) * ax +
                       core::uniform(-jitter, jitter, s.seed, id, Purpose::block_jitter, 0);
      const double y = (static_cast<double>(q / nx) + 0.5) * ay +
                       core::uniform(-jitter, jitter, s.seed, id, Purpose::block_jitter, 1);
      const double z = z_floor + (static_cast<double>(layer) + 0.5) * spacing;
      st.particles.add(id, species, false, r, core::sphere_mass(r), Vec3(x, y, z));
      top = std::max(top, z + 0.5 * spacing);
    }
  return top;
}

// A homogeneous mixture: one loose simple-cubic lattice whose spacing clears the largest
// coarse diameter; each site holds one coarse sphere or a k x k x k cube of fines, k as
// many fine spacings as fit in a site. Which sites are coarse is drawn at random, so the
// mixture is uniform on the scale of a coarse diameter. Fines get their ids first. Below
// alpha = 2 a site holds a single fine, so the block starts loose (a fine per coarse-sized
// site) and needs a longer settle_max_time.
double add_mixed_block(const PileSpec& s, core::State& st, std::uint64_t& next_id,
                       const BlockCounts& n, double z_floor) {
  const double fine_spacing = (1.0 + s.size_spread) * 1.05;
  const double spacing = std::max(1.0, s.alpha) * fine_spacing;
  const int k = std::max(1, static_cast<int>(spacing / fine_spacing + 1e-9));
  const std::uint64_t per_site = static_cast<std::uint64_t>(k) * k * k;
  const std::uint64_t fine_sites = (n.fine + per_site - 1) / per_site;
  const std::uint64_t sites = fine_sites + n.coarse;
  if (sites == 0) return z_floor;
  const int nx = std::max(1, static_cast<int>(s.length / spacing));
  const int ny = std::max(1, static_cast<int>(s.width / spacing));
  const double ax = s.length / nx, ay = s.width / ny;
  const std::uint64_t per_layer = static_cast<std::uint64_t>(nx) * ny;

  // coarse[q]: site q holds a coarse sphere; the n.coarse sites with the smallest keys do.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> keys;
  for (std::uint64_t q = 0; q < sites; ++q)
    keys.push_back({core::random_bits(s.seed, q, Purpose::block_order, 2), q});
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint8_t> coarse(sites, 0);
  for (std::uint64_t q = 0; q < n.coarse; ++q) coarse[keys[q].second] = 1;

  auto site_corner = [&](std::uint64_t q) {
    const std::uint64_t layer = q / per_layer, c = q % per_layer;
    return Vec3((static_cast<double>(c % nx)) * ax, (static_cast<double>(c / nx)) * ay,
                z_floor + static_cast<double>(layer) * spacing);
  };
  double top = z_floor;
  std::uint64_t fines_left = n.fine;
  for (std::uint64_t q = 0; q < sites; ++q) {
    if (coarse[q]) continue;
    const Vec3 corner = site_corner(q);
    const double sub_x = ax / k, sub_y = ay / k;
    for (int c = 0; c < k * k * k && fines_left > 0; ++c, --fines_left) {
      const std::uint64_t id = next_id++;
      const double r = 0.5 * draw_diameter(s, 1.0, id);
      const Vec3 x = corner + Vec3((c % k + 0.5) * sub_x, ((c / k) % k + 0.5) * sub_y,
                                   (c / (k * k) + 0.5) * fine_spacing);
      st.particles.add(id, Species::fine, false, r, core::sphere_mass(r), x);
    }
    top = std::max(top, corner.z() + spacing);
  }
  for (std::uint64_t q = 0; q < sites; ++q) {
    if (!coarse[q]) continue;
    const Vec3 corner = site_corner(q);
    const std::uint64_t id = next_id++;
    const double r = 0.5 * draw_diameter(s, s.alpha, id);
    st.particles.add(id, Species::coarse, false, r, core::sphere_mass(r),
                     corner + Vec3(0.5 * ax, 0.5 * ay, 0.5 * spacing));
    top = std::max(top, corner.z() + spacing);
  }
  return top;
}

}  // namespace

BaseLayout parse_base_layout(const std::string& name) {
  if (name == "jittered") return BaseLayout::jittered;
  if (name == "hexagonal") return BaseLayout::hexagonal;
  if (name == "square") return BaseLayout::square;
  throw std::invalid_argument("unknown base layout \"" + name +
                              "\": expected \"jittered\", \"hexagonal\" or \"square\"");
}

Layout parse_layout(const std::string& name) {
  if (name == "stacked") return Layout::stacked;
  if (name == "inverted") return Layout::inverted;
  if (name == "mixed") return Layout::mixed;
  throw std::invalid_argument("unknown pile layout \"" + name +
                              "\": expected \"stacked\", \"inverted\" or \"mixed\"");
}

BlockCounts block_counts(const PileSpec& s) {
  const double solid = s.resting_packing * s.length * s.width * s.resting_height;
  const double v_fine = kPi / 6.0, v_coarse = kPi / 6.0 * s.alpha * s.alpha * s.alpha;
  BlockCounts n;
  const double fc = s.coarse_mass_fraction;
  if (fc >= 1.0) {
    n.coarse = static_cast<std::uint64_t>(std::llround(solid / v_coarse));
    return n;
  }
  n.coarse = static_cast<std::uint64_t>(std::llround(fc * solid / v_coarse));
  if (n.coarse == 0) {
    n.fine = static_cast<std::uint64_t>(std::llround(solid / v_fine));
    return n;
  }
  // Given N_c, the N_f that makes the count formula closest to f_c.
  const double a3 = s.alpha * s.alpha * s.alpha;
  n.fine = static_cast<std::uint64_t>(std::llround(n.coarse * a3 * (1.0 - fc) / fc));
  return n;
}

double coarse_mass_fraction(const BlockCounts& n, double alpha) {
  const double c = static_cast<double>(n.coarse) * alpha * alpha * alpha;
  return c / (static_cast<double>(n.fine) + c);
}

Pile build_pile(const PileSpec& s) {
  if (!(s.alpha >= 1.0)) throw std::invalid_argument("particles.alpha must be >= 1");
  Pile pile;
  pile.state.box = {s.length, s.width};
  pile.blocks = block_counts(s);
  std::uint64_t next_id = 0;
  add_base(s, pile.state, next_id, pile.base_top);
  pile.base_count = next_id;
  const double gap = 0.1, floor = pile.base_top + gap;
  switch (s.layout) {
    case Layout::stacked: {
      const double fine_top =
          add_block(s, pile.state, next_id, pile.blocks.fine, Species::fine, 1.0, floor);
      add_block(s, pile.state, next_id, pile.blocks.coarse, Species::coarse, s.alpha,
                fine_top + gap);
      break;
    }
    case Layout::inverted: {
      // Ids stay fines-first; only the heights of the blocks swap.
      const std::uint64_t fine_ids = next_id;
      std::uint64_t coarse_ids = fine_ids + pile.blocks.fine;
      core::State coarse_part;
      const double coarse_top = add_block(s, coarse_part, coarse_ids, pile.blocks.coarse,
                                          Species::coarse, s.alpha, floor);
      add_block(s, pile.state, next_id, pile.blocks.fine, Species::fine, 1.0, coarse_top + gap);
      const core::Particles& c = coarse_part.particles;
      for (std::size_t i = 0; i < c.size(); ++i)
        pile.state.particles.add(c.id[i], c.species[i], false, c.radius[i], c.mass[i],
                                 c.position[i]);
      next_id = coarse_ids;
      break;
    }
    case Layout::mixed:
      add_mixed_block(s, pile.state, next_id, pile.blocks, floor);
      break;
  }
  return pile;
}

}  // namespace chute::experiments
