// This rank's part of a domain-decomposed engine (README "Running on a cluster"): the
// sub-domains and their cuts, this rank's neighbours under them, and the halo between them
// (which owned particles each neighbour holds as ghosts, how many ghosts each sends here,
// and the message buffers, kept between steps). It moves particles to their owners, builds
// the ghosts at a rebuild and updates them every step; the engine (Simulation::Impl)
// decides when, and keeps the particles (owned first, then the ghosts in the order the
// neighbours sent them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/comm.hpp"
#include "core/decomposition.hpp"
#include "core/neighbor_list.hpp"
#include "core/state.hpp"

namespace chute::core {

class RankPart {
 public:
  // The sub-domains for comm's ranks over `box`, at first with equal cuts; the ghost width
  // is the largest contact range, 2 largest_radius + skin. Throws std::invalid_argument if
  // the box is too small for the ranks (with the minimum).
  RankPart(std::shared_ptr<Comm> comm, const Box& box, double largest_radius, double skin);

  // A new skin changes the ghost width (the cuts start equal again; the next rebuild
  // balances them). Throws as the constructor does.
  void set_skin(const Box& box, double skin);

  int owner(const Vec3& x) const { return domain_.owner(x); }
  const Decomposition& domain() const { return domain_; }
  const std::vector<int>& peers() const { return peers_; }
  std::size_t ghosts() const { return ghosts_; }

  // ---- at a rebuild, on every rank alike ----

  // New cuts from each owned particle's cost (p[0, cost.size())): integer costs summed over
  // the ranks exactly, so every rank places the same cuts. Then this rank's neighbours
  // under them.
  void balance_cuts(const Particles& p, const std::vector<std::uint64_t>& cost);
  // The owned particles p (no ghosts) to their owners under the cuts, with their
  // histories: to the neighbours only, unless some particle's new owner is no neighbour
  // (cuts that moved more than a sub-domain, as at the first rebuild after the initial
  // equal cuts); then, on every rank alike, one all-to-all. Arrivals are appended in rank
  // order either way. Returns the particles that changed owner, over all ranks.
  std::uint64_t migrate(Particles& p, std::vector<PairHistory>& pairs,
                        std::vector<WallHistory>& walls);
  // The ghosts: each owned particle p[0, owned) within its contact reach (r + largest
  // radius + skin) of a neighbour's sub-domain to that neighbour, with the histories keyed
  // by it; the neighbours' ghosts appended to p, their histories to `pairs` (`pairs` and
  // `walls` sorted by id_pair_less and by id, as packing them needs).
  void exchange_ghosts(Particles& p, std::size_t owned, double skin,
                       std::vector<PairHistory>& pairs, const std::vector<WallHistory>& walls);
  // Where this rank's grids start (core/neighbor_list.hpp): a ghost width before its
  // sub-domain along each axis that is cut, so that it bins its sub-domain and ghost layer
  // only; along an uncut axis, the whole box.
  BinOrigin bin_origin(const Box& box) const;

  // ---- between rebuilds ----

  // The ghosts' new positions, velocities and spins (exact bits, so a pair split over two
  // ranks sees the same inputs), in the order of the last exchange_ghosts: posted by
  // begin (from p's owned particles), moved on by progress, received into p's ghosts by
  // finish. The buffers are reused: a step allocates nothing here.
  void begin_ghost_update(const Particles& p);
  void progress_ghost_update() { comm_->progress_exchange_peers(); }
  void finish_ghost_update(Particles& p, std::size_t owned);

 private:
  std::shared_ptr<Comm> comm_;
  Decomposition domain_;
  double largest_radius_;
  std::vector<int> peers_;  // ascending; slot i of the vectors below is peers_[i]
  // Per peer, the owned particles it holds as ghosts, in the order it stores them.
  std::vector<std::vector<std::uint32_t>> ghost_send_;
  // Per peer, the ghosts it sent here at the last rebuild: the size of its updates.
  std::vector<std::size_t> ghosts_from_;
  std::size_t ghosts_ = 0;
  std::vector<std::string> peer_send_, peer_recv_;
};

}  // namespace chute::core
