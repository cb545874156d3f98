// The pieces of the neighbour-only exchange that need no MPI: which sub-domains are a
// rank's neighbours (core/decomposition), and the neighbour list binned over a rank's part
// of the box (core/neighbor_list, BinOrigin) finding the same pairs as over the whole box.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "core/decomposition.hpp"
#include "core/neighbor_list.hpp"
#include "core/simulation.hpp"
#include "support/agitated_pile.hpp"
#include "support/scoped_env.hpp"
#include "core/rng.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

core::Box box_of(double lx, double ly) {
  core::Box b;
  b.lx = lx;
  b.ly = ly;
  return b;
}

// Every point of r's sub-domain on a lattice, and for each rank s whether near(s, x, w)
// holds for one of them: the ranks a ghost of r's can go to.
std::set<int> ranks_near(const core::Decomposition& d, int r, double w) {
  std::set<int> out;
  const int ix = r % d.px(), iy = r / d.px();
  const auto& xc = d.x_cuts();
  const auto& yc = d.y_cuts();
  for (int a = 0; a < 40; ++a)
    for (int b = 0; b < 40; ++b) {
      const double x = xc[ix] + (xc[ix + 1] - xc[ix]) * a / 40.0;
      const double y = yc[iy] + (yc[iy + 1] - yc[iy]) * b / 40.0;
      for (int s = 0; s < d.ranks(); ++s)
        if (s != r && d.near(s, core::Vec3(x, y, 0.0), w)) out.insert(s);
    }
  return out;
}

}  // namespace

TEST_CASE("a rank's neighbours: at most 8, symmetric, and every rank a ghost can go to",
          "[decomposition]") {
  // ranks -> the neighbours of each in the grid the decomposition picks for a 60 x 50 box
  const std::vector<std::pair<int, std::size_t>> cases = {
      {1, 0}, {2, 1}, {3, 2}, {4, 3}, {6, 5}, {9, 8}, {16, 8}, {25, 8}};
  const core::Box box = box_of(60.0, 50.0);
  const double w = 8.95;
  for (const auto& [ranks, expected] : cases) {
    INFO("ranks " << ranks);
    core::Decomposition d(box, ranks, w);
    for (int r = 0; r < ranks; ++r) {
      const std::vector<int> nb = d.neighbours(r);
      CHECK(nb.size() == expected);
      CHECK(std::is_sorted(nb.begin(), nb.end()));
      CHECK(std::find(nb.begin(), nb.end(), r) == nb.end());
      for (int s : nb) {
        const std::vector<int> back = d.neighbours(s);
        CHECK(std::find(back.begin(), back.end(), r) != back.end());
      }
      const std::set<int> near = ranks_near(d, r, w);
      for (int s : near) CHECK(std::find(nb.begin(), nb.end(), s) != nb.end());
    }
  }
}

TEST_CASE("neighbours follow cuts moved by cost", "[decomposition]") {
  const core::Box box = box_of(60.0, 50.0);
  core::Decomposition d(box, 16, 8.95);  // 4 x 4
  REQUIRE(d.px() == 4);
  // all the cost in the first third of x: the cuts crowd there, each part still at least
  // the ghost width
  std::vector<std::uint64_t> xc(d.x_bins(), 0), yc(d.y_bins(), 1);
  for (int b = 0; b < d.x_bins() / 3; ++b) xc[b] = 100;
  d.balance(xc, yc);
  CHECK(d.x_cuts()[1] < 14.9);
  for (int k = 0; k < 4; ++k) CHECK(d.x_cuts()[k + 1] - d.x_cuts()[k] >= 8.95);
  for (int r = 0; r < 16; ++r) {
    const std::vector<int> nb = d.neighbours(r);
    CHECK(nb.size() == 8);
    const std::set<int> near = ranks_near(d, r, 8.95);
    for (int s : near) CHECK(std::find(nb.begin(), nb.end(), s) != nb.end());
  }
}

TEST_CASE("the neighbour list over a rank's part of the box finds the same pairs", "[neighbors]") {
  const core::State s = test::agitated_pile(24.0, 24.0);
  const core::Box& box = s.box;
  const double skin = 0.15;
  double rmax = 0;
  for (double r : s.particles.radius) rmax = std::max(rmax, r);
  const double w = 2 * rmax + skin;
  auto pairs_of = [&](const core::Particles& p, std::size_t owned, const core::BinOrigin& o) {
    core::NeighborList nl;
    nl.build(p, box, skin, owned, o);
    std::set<std::pair<std::uint64_t, std::uint64_t>> out;
    for (const auto& c : nl.pairs()) {
      const auto a = p.id[c.i], b = p.id[c.j];
      out.insert({std::min(a, b), std::max(a, b)});
    }
    return out;
  };
  // each rank of a 4 x 4 grid: its owned particles and those within the ghost width
  core::Decomposition d(box, 16, w);
  REQUIRE(d.px() * d.py() == 16);
  for (int r = 0; r < 16; ++r) {
    INFO("rank " << r);
    std::vector<std::size_t> mine, ghosts;
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
      if (d.owner(s.particles.position[k]) == r)
        mine.push_back(k);
      else if (d.near(r, s.particles.position[k], w))
        ghosts.push_back(k);
    }
    std::vector<std::size_t> order = mine;
    order.insert(order.end(), ghosts.begin(), ghosts.end());
    core::Particles p = s.particles;
    p.permute(order);
    core::BinOrigin o;
    const double before = w * (1 + 1e-6) + 1e-6;
    o.x = o.y = true;
    o.x0 = d.x_cuts()[r % 4] - before;
    o.y0 = d.y_cuts()[r / 4] - before;
    if (o.x0 < 0) o.x0 += box.lx;
    if (o.y0 < 0) o.y0 += box.ly;
    // 24 x 24 box, 6 x 6 parts with 5.0 of ghosts on each side: narrow enough that both
    // axes are binned over the part alone
    const auto whole = pairs_of(p, mine.size(), {});
    const auto part = pairs_of(p, mine.size(), o);
    CHECK(whole.size() > 0);
    CHECK(part == whole);
    // and the spatial order is a permutation
    core::NeighborList nl;
    std::vector<std::size_t> so = nl.spatial_order(p, box, o);
    std::sort(so.begin(), so.end());
    for (std::size_t k = 0; k < so.size(); ++k) CHECK(so[k] == k);
  }
}

TEST_CASE("CHUTE_HALO_OVERLAP is 0 or 1, and anything else is refused naming it",
          "[core][ranks]") {
  // The switch of the ghost update's overlap with the interior pairs (a comparison only:
  // the bits are the same either way, as the MPI digest tests check with it on).
  const core::State pile = test::agitated_pile();
  for (const char* ok : {"0", "1", ""}) {
    test::ScopedEnv env("CHUTE_HALO_OVERLAP", ok);
    CHECK_NOTHROW(core::Simulation(pile, core::SimulationParams{}));
  }
  test::ScopedEnv env("CHUTE_HALO_OVERLAP", "yes");
  CHECK_THROWS_WITH(core::Simulation(pile, core::SimulationParams{}),
                    Catch::Contains("CHUTE_HALO_OVERLAP") && Catch::Contains("expected 0 or 1"));
}
