// core/rank_part.hpp as a unit, over the ranks this binary was started with: after the cuts
// move and the particles migrate, every particle lives on exactly one rank, its owner; the
// ghosts a rank receives are exactly the particles of its neighbours within contact reach
// of its sub-domain; a ghost update brings the owners' new velocities, to the bit; and the
// grids start a ghost width before the sub-domain along the axes that are cut. Every rank
// runs the test body (tests/mpi/spmd_main.cpp); CTest runs it on 1, 2, 4, 9 and 16 ranks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <set>
#include <vector>

#include "core/comm.hpp"
#include "core/rank_part.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;
using namespace chute::core;

namespace {

Vec3 test_velocity(std::uint64_t id) {
  return Vec3(0.001 * static_cast<double>(id), -0.5, 0.25 + 1e-9 * static_cast<double>(id));
}

}  // namespace

TEST_CASE("a rank part moves every particle to its owner and builds exactly the ghosts",
          "[mpi]") {
  const std::shared_ptr<Comm> world = world_comm();
  const int me = world->rank(), ranks = world->size();
  const State pile = test::agitated_pile(24.0, 24.0);  // wide enough for 4 x 4
  const Particles& all = pile.particles;
  double largest = 0;
  for (double r : all.radius) largest = std::max(largest, r);
  const double skin = 0.15;
  RankPart part(world, pile.box, largest, skin);

  // start from every third particle on each rank, whoever owns it
  Particles p;
  for (std::size_t k = static_cast<std::size_t>(me); k < all.size(); k += static_cast<std::size_t>(ranks)) {
    const std::size_t i = p.add(all.id[k], all.species[k], all.frozen[k] != 0, all.radius[k],
                                all.mass[k], all.position[k]);
    p.velocity[i] = all.velocity[k];
  }
  part.balance_cuts(p, std::vector<std::uint64_t>(p.size(), 1));
  std::vector<PairHistory> pairs;
  std::vector<WallHistory> walls;
  const std::uint64_t moved = part.migrate(p, pairs, walls);
  if (ranks > 1) CHECK(moved > 0);
  for (std::size_t k = 0; k < p.size(); ++k) CHECK(part.owner(p.position[k]) == me);
  // every particle exactly once over the ranks: count, sum of ids, sum of squared ids
  std::vector<std::uint64_t> totals{p.size(), 0, 0};
  for (std::uint64_t id : p.id) totals[1] += id, totals[2] += id * id;
  world->sum(totals);
  std::uint64_t ids = 0, squares = 0;
  for (std::uint64_t id : all.id) ids += id, squares += id * id;
  CHECK(totals == std::vector<std::uint64_t>{all.size(), ids, squares});

  // the ghosts: the neighbours' particles within r + largest + skin of this sub-domain
  const std::size_t owned = p.size();
  part.exchange_ghosts(p, owned, skin, pairs, walls);
  std::set<std::uint64_t> expected, got(p.id.begin() + static_cast<std::ptrdiff_t>(owned), p.id.end());
  const std::set<int> peers(part.peers().begin(), part.peers().end());
  for (std::size_t k = 0; k < all.size(); ++k) {
    const int owner = part.owner(all.position[k]);
    if (owner == me || !peers.count(owner)) continue;
    if (part.domain().near(me, all.position[k], all.radius[k] + largest + skin))
      expected.insert(all.id[k]);
  }
  CHECK(got == expected);
  CHECK(part.ghosts() == p.size() - owned);
  CHECK(got.size() == p.size() - owned);  // no ghost twice
  if (ranks > 1) CHECK_FALSE(expected.empty());

  // a ghost update: the owners' new velocities arrive, bit for bit
  for (std::size_t k = 0; k < owned; ++k) p.velocity[k] = test_velocity(p.id[k]);
  part.begin_ghost_update(p);
  part.progress_ghost_update();
  part.finish_ghost_update(p, owned);
  for (std::size_t k = owned; k < p.size(); ++k) {
    const Vec3 want = test_velocity(p.id[k]);
    for (int c = 0; c < 3; ++c)
      CHECK(std::bit_cast<std::uint64_t>(p.velocity[k][c]) == std::bit_cast<std::uint64_t>(want[c]));
  }

  const BinOrigin origin = part.bin_origin(pile.box);
  CHECK(origin.x == (part.domain().px() > 1));
  CHECK(origin.y == (part.domain().py() > 1));
}
