// The engine's pair lists: an outer Verlet list of every pair within the skin, built anew
// when some particle has moved half the skin; and the list the steps use, chosen from the
// outer one with a thinner, self-tuning skin and built from it, cheaply, when some particle
// has moved half of that. With each, every particle's entries in partner-id order: the
// fixed order in which the gather sums its contacts (core/contact_gather.hpp). Neither list
// changes a bit of the trajectory: the forces are summed over the touching pairs in
// partner-id order, whichever list holds them.
//
// The lists own their pairs, the contact state on them (springs, flags, the contact law's
// slots) and the positions they were built at. They see the particles in the engine's
// memory order, p[0, owned) owned and the rest ghosts (core/simulation_impl.hpp); which
// build runs when is the engine's decision (Simulation::Impl::list_update).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/contact_gather.hpp"
#include "core/contact_kernel.hpp"
#include "core/neighbor_list.hpp"
#include "core/pair_phase.hpp"
#include "core/state.hpp"

namespace chute::core {

// The order of pair histories keyed by ids: by the lower id, then the higher.
inline bool id_pair_less(const PairHistory& a, const PairHistory& b) {
  return a.id_a != b.id_a ? a.id_a < b.id_a : a.id_b < b.id_b;
}

class PairLists {
 public:
  // ---- builds ----

  // Before an outer build: an inner skin in (0, skin], a sixteenth of it to start with.
  void prepare_inner_skin(double skin);

  // The outer list: every pair of p within `skin` (binned from `origin`, pairs of two
  // ghosts skipped), in one canonical orientation, lower id first: a pair split over two
  // ranks is then evaluated on both from the same inputs in the same order (the kernel's
  // result only changes sign with the orientation, exactly). A pair found in `springs`
  // (sorted by id_pair_less) starts touching with that spring. Then the inner list from it
  // (build_inner with `ghosts_last` and `step`).
  void build_outer(const Particles& p, std::size_t owned, const Box& box, double skin,
                   const BinOrigin& origin, const std::vector<PairHistory>& springs,
                   const ContactCoefficients& coef, bool ghosts_last, std::uint64_t step);

  // The inner list from the outer one: the pairs within inner_skin(), with the springs and
  // flags of the current list (a pair left out is farther apart than it can touch: its
  // spring is forgotten, as the pair phase would), their gather entries and the distance
  // test's copies. If `ghosts_last`, the pairs with a ghost come after the others
  // (PairList::interior).
  void build_inner(const Particles& p, std::size_t owned, const Box& box, bool ghosts_last,
                   std::uint64_t step);

  // The costs the threads' splits are weighted by, from the last inner build: per pair (a
  // touching pair costs about five times an open one, measured on the chute benchmark),
  // and per owned particle for the gather and the integrator (its touching entries; a
  // frozen particle is skipped by both).
  std::vector<double> pair_costs() const;
  std::vector<double> particle_costs(const Particles& p, std::size_t owned) const;

  // ---- between builds ----

  bool valid() const { return valid_; }
  double inner_skin() const { return inner_skin_; }
  std::uint64_t last_build_step() const { return last_build_step_; }
  // The positions at the last build, inner or outer (nullptr before the first).
  const Vec3* built_at() const { return valid_ ? position_at_build_.data() : nullptr; }

  // Whether an owned particle has moved more than inner_skin/2 since the last build.
  bool moved_past_half_skin(const Particles& p, std::size_t owned, const Box& box) const;
  // Whether an owned particle has moved so far since the outer build that the outer list
  // may lack a pair a new inner list needs: more than (outer skin - inner skin)/2, less a
  // margin for the rounding of the distances.
  bool moved_past_outer(const Particles& p, std::size_t owned, const Box& box) const;
  // The inner skin for the next inner list, from the steps the last one lasted: a rebuild
  // of it costs two to four steps, a thinner list makes every step cheaper; 50-200 steps
  // between rebuilds (25-100 made alpha = 8 2.7 % slower in the benchmark's chute). The
  // steps between rebuilds are the same on every rank, so every rank picks the same skin.
  // At most `ceiling` and the outer skin: while the engine still grows the outer skin
  // (Simulation::Impl::next_outer_skin) it keeps the inner one at half of it, so that an
  // inner rebuild does not force an outer one and the outer list's lifetime tells how far
  // it should grow.
  void adapt_inner_skin(std::uint64_t step, double ceiling);

  // What the pair phase reads and writes.
  PairList pair_view();
  // What the gather reads and writes of the lists (ContactGather's fields of that name).
  struct GatherView {
    const std::uint32_t* start;
    const GatherEntry* entries;
    GatherEntry* touching_entries;
    std::uint32_t* count;
    std::uint8_t* stale;
    const std::uint8_t* touching;
    const ContactResult* slot;
  };
  GatherView gather_view();
  // Pair k's contact opened or closed: its particles' touching entries are refilled before
  // their gather.
  void mark_changed(std::uint32_t k) { stale_entries_[pairs_[k].i] = stale_entries_[pairs_[k].j] = 1; }

  // The touching pairs' springs keyed by ids (as seen by the lower id), sorted; over ranks,
  // only the pairs whose lower id this rank owns (the other side's copy has the same bits).
  void collect_springs(const Particles& p, std::size_t owned, std::vector<PairHistory>& out) const;

  std::size_t size() const { return pairs_.size(); }
  std::size_t interior() const { return interior_; }
  // Touching pairs with a ghost (split over two ranks).
  std::size_t split_touching(std::size_t owned) const;
  // Particle k's entries in the inner list (both sides of its pairs).
  std::size_t entries_of(std::size_t k) const { return gather_start_[k + 1] - gather_start_[k]; }
  bool has_entries_for(std::size_t owned) const { return valid_ && gather_start_.size() > owned; }
  // A memory order that groups particles by cell (NeighborList::spatial_order).
  std::vector<std::size_t> spatial_order(const Particles& p, const Box& box,
                                         const BinOrigin& origin = {}) const {
    return neighbors_.spatial_order(p, box, origin);
  }

 private:
  // Per particle, its outer pair slots ordered by partner id: the fixed summation order.
  void build_gather_lists(const Particles& p, std::size_t owned);

  NeighborList neighbors_;
  // The outer list and each particle's entries of it in partner-id order, with the
  // positions it was built at.
  std::vector<PairRecord> outer_pairs_;
  std::vector<std::uint32_t> outer_gather_start_;
  std::vector<GatherEntry> outer_gather_;
  std::vector<Vec3> position_at_outer_build_;
  double outer_skin_ = 0.0;

  // The list the steps use and the contact state that lives on it: pairs_[k] is
  // outer_pairs_[inner_to_outer_[k]].
  double inner_skin_ = 0.0;
  std::uint64_t last_build_step_ = 0;  // of the last build, inner or outer
  std::vector<std::uint32_t> inner_to_outer_;
  std::vector<PairRecord> pairs_;
  std::size_t interior_ = 0;
  std::vector<double> spring_;  // 3 per pair, as seen by pairs_[k].i
  std::vector<std::uint8_t> touching_;
  std::vector<ContactResult> slots_;
  std::vector<std::uint8_t> closed_;  // at the last inner build: the splits' costs
  // The batched path's copy of what its distance test reads (core/candidate_scan.hpp):
  // per pair 3 i and 3 j, and (r_i + r_j)^2. Made at each build where the indices fit.
  std::vector<std::int32_t> pair_offsets_;
  std::vector<double> reach_sq_;
  bool batched_available_ = false;
  std::vector<std::uint32_t> gather_start_;
  std::vector<GatherEntry> gather_;
  // Per particle k, its touching entries of gather_, in the same order:
  // gather_touching_[gather_start_[k] .. + touching_entries_[k]). Few pairs open or close in
  // a step (about 0.5 % of the touching ones in the benchmark's chutes), so the gather reads
  // these instead of testing every candidate's flag, and refills a particle's list before
  // its gather when one of its pairs changed (stale_entries_[k], mark_changed).
  std::vector<GatherEntry> gather_touching_;
  std::vector<std::uint32_t> touching_entries_;
  std::vector<std::uint8_t> stale_entries_;
  std::vector<Vec3> position_at_build_;  // at the last build, inner or outer
  bool valid_ = false;
};

}  // namespace chute::core
