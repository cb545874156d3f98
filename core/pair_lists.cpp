#include "core/pair_lists.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/contact_law.hpp"
#include "core/kick_drift.hpp"
#include "core/work_split.hpp"

namespace chute::core {

namespace {

// The outer pairs closer than r_i + r_j + inner_skin (a NaN distance counts, as in the pair
// phase), block by block of the outer list, each thread's blocks concatenated in order.
// Within a block, the pairs closed now come first: the pairs a step reads and writes the
// most (their springs, records and slots) then sit side by side in memory, and fill whole
// cache lines (at alpha = 8 about half the list touches, at alpha = 1 a fifth). The order
// changes no bit: each pair's result is its own, and the gather sums in partner-id order.
// closed_outer[o]: outer pair o touches now (it also weights the threads' work, split_work).
std::vector<std::uint32_t> pairs_within(const std::vector<PairRecord>& outer,
                                        const std::vector<Vec3>& position,
                                        const PeriodicSeparation& separation, double inner_skin,
                                        bool parallel, std::vector<std::uint8_t>& closed_outer) {
  const std::size_t n_outer = outer.size();
  closed_outer.assign(n_outer, 0);
  const int threads = parallel ? omp_get_max_threads() : 1;
  std::vector<std::vector<std::uint32_t>> found(static_cast<std::size_t>(threads));
  constexpr std::size_t kBlock = 2048;  // outer pairs: a few hundred particles' pairs
  const std::size_t blocks = (n_outer + kBlock - 1) / kBlock;
#pragma omp parallel num_threads(threads)
  {
    // each thread's own vectors until the end: the vectors' headers side by side in
    // `found` would share a cache line that every push_back writes (on two threads this
    // pass ran no faster than on one)
    std::vector<std::uint32_t> out, open;
#pragma omp for schedule(static) nowait
    for (std::size_t b = 0; b < blocks; ++b) {
      open.clear();
      for (std::size_t o = b * kBlock; o < std::min(n_outer, (b + 1) * kBlock); ++o) {
        const PairRecord& pr = outer[o];
        double d[3];
        const double rsq = separation(position[pr.i], position[pr.j], d);
        const double reach = pr.radsum + inner_skin;
        const bool closed = rsq < pr.radsum * pr.radsum;
        closed_outer[o] = closed;
        if (!(rsq >= reach * reach)) (closed ? out : open).push_back(static_cast<std::uint32_t>(o));
      }
      out.insert(out.end(), open.begin(), open.end());
    }
    found[static_cast<std::size_t>(omp_get_thread_num())] = std::move(out);
  }
  std::vector<std::uint32_t> chosen;
  for (const auto& f : found) chosen.insert(chosen.end(), f.begin(), f.end());
  return chosen;
}

// Each particle's entries of the chosen pairs: its outer entries whose pair was chosen, in
// the same partner-id order. slot_of[o]: outer pair o's index in the chosen list, or
// UINT32_MAX.
void select_gather(const std::vector<std::uint32_t>& outer_gather_start,
                   const std::vector<GatherEntry>& outer_gather,
                   const std::vector<std::uint32_t>& slot_of, std::size_t n, bool parallel,
                   std::vector<std::uint32_t>& gather_start, std::vector<GatherEntry>& gather) {
  gather_start.assign(n + 1, 0);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t c = 0;
    for (std::uint32_t q = outer_gather_start[k]; q < outer_gather_start[k + 1]; ++q)
      c += slot_of[outer_gather[q].slot] != UINT32_MAX;
    gather_start[k + 1] = c;
  }
  for (std::size_t k = 0; k < n; ++k) gather_start[k + 1] += gather_start[k];
  gather.resize(gather_start[n]);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t k = 0; k < n; ++k) {
    GatherEntry* out = gather.data() + gather_start[k];
    for (std::uint32_t q = outer_gather_start[k]; q < outer_gather_start[k + 1]; ++q) {
      const std::uint32_t m = slot_of[outer_gather[q].slot];
      if (m != UINT32_MAX) *out++ = {m, outer_gather[q].is_j};
    }
  }
}

}  // namespace

void PairLists::prepare_inner_skin(double skin) {
  if (!(inner_skin_ > 0.0) || inner_skin_ > skin) inner_skin_ = skin / 16;
}

void PairLists::build_outer(const Particles& p, std::size_t owned, const Box& box, double skin,
                            const BinOrigin& origin, const std::vector<PairHistory>& springs,
                            const ContactCoefficients& coef, bool ghosts_last,
                            std::uint64_t step) {
  neighbors_.build(p, box, skin, owned, origin);
  const auto& cand = neighbors_.pairs();
  outer_pairs_.resize(cand.size());
  spring_.assign(3 * cand.size(), 0.0);
  touching_.assign(cand.size(), 0);
  // each pair's own record, spring and flag: any thread may take any pair
#pragma omp parallel for schedule(static) if (cand.size() > kParallelMin)
  for (std::size_t k = 0; k < cand.size(); ++k) {
    const bool lower_first = p.id[cand[k].i] < p.id[cand[k].j];
    const std::uint32_t i = lower_first ? cand[k].i : cand[k].j;
    const std::uint32_t j = lower_first ? cand[k].j : cand[k].i;
    const double m_eff = effective_mass(p.mass[i], p.mass[j], p.frozen[i], p.frozen[j]);
    outer_pairs_[k] = {i, j, p.radius[i] + p.radius[j],
                       coef.damping_factor * std::sqrt(m_eff * coef.k_n)};
    if (springs.empty()) continue;
    const bool flip = p.id[i] > p.id[j];
    PairHistory key;
    key.id_a = flip ? p.id[j] : p.id[i];
    key.id_b = flip ? p.id[i] : p.id[j];
    auto it = std::lower_bound(springs.begin(), springs.end(), key, id_pair_less);
    if (it != springs.end() && it->id_a == key.id_a && it->id_b == key.id_b) {
      const Vec3 d = flip ? Vec3(-it->displacement) : it->displacement;
      spring_[3 * k] = d.x();
      spring_[3 * k + 1] = d.y();
      spring_[3 * k + 2] = d.z();
      touching_[k] = 1;
    }
  }
  // The per-particle lists in partner-id order. The inner list is chosen from the outer one
  // (build_inner), starting from all of it: the springs and flags above are the outer pairs'.
  build_gather_lists(p, owned);
  inner_to_outer_.resize(outer_pairs_.size());
  std::iota(inner_to_outer_.begin(), inner_to_outer_.end(), 0u);
  position_at_outer_build_ = p.position;
  outer_skin_ = skin;
  valid_ = true;
  build_inner(p, owned, box, ghosts_last, step);
}

void PairLists::build_inner(const Particles& p, std::size_t owned, const Box& box,
                            bool ghosts_last, std::uint64_t step) {
  const std::size_t n_outer = outer_pairs_.size();
  const bool parallel = n_outer > kParallelMin;
  // Each outer pair's index in the current list (none: UINT32_MAX).
  std::vector<std::uint32_t> slot_of(n_outer, UINT32_MAX);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t q = 0; q < inner_to_outer_.size(); ++q)
    slot_of[inner_to_outer_[q]] = static_cast<std::uint32_t>(q);

  std::vector<std::uint8_t> closed_outer;
  std::vector<std::uint32_t> chosen =
      pairs_within(outer_pairs_, p.position, PeriodicSeparation(box), inner_skin_, parallel,
                   closed_outer);
  const std::size_t n_pairs = chosen.size();
  // Over ranks, the pairs with no ghost first (evaluated while the ghost update travels),
  // each part in its order above.
  interior_ = n_pairs;
  if (ghosts_last) {
    const auto ghost_free = [&](std::uint32_t o) {
      return outer_pairs_[o].i < owned && outer_pairs_[o].j < owned;
    };
    interior_ = static_cast<std::size_t>(
        std::stable_partition(chosen.begin(), chosen.end(), ghost_free) - chosen.begin());
  }
  std::vector<std::uint8_t> closed(n_pairs);

  // Springs and flags carried from the current list by outer index. A pair left out is
  // farther apart than it can touch: its spring is forgotten, as the pair phase would.
  std::vector<double> new_spring(3 * n_pairs, 0.0);
  std::vector<std::uint8_t> new_touching(n_pairs, 0);
  pairs_.resize(n_pairs);
  slots_.resize(n_pairs);
  // The batched distance test gathers positions by 32-bit index (3 per particle).
  const std::size_t n = p.size();
  batched_available_ = n <= static_cast<std::size_t>(INT32_MAX / 3);
  pair_offsets_.resize(batched_available_ ? 2 * n_pairs : 0);
  reach_sq_.resize(batched_available_ ? n_pairs : 0);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t m = 0; m < n_pairs; ++m) {
    const PairRecord& pr = pairs_[m] = outer_pairs_[chosen[m]];
    closed[m] = closed_outer[chosen[m]];
    if (batched_available_) {
      pair_offsets_[2 * m] = static_cast<std::int32_t>(3 * pr.i);
      pair_offsets_[2 * m + 1] = static_cast<std::int32_t>(3 * pr.j);
      reach_sq_[m] = pr.radsum * pr.radsum;
    }
    const std::uint32_t q = slot_of[chosen[m]];
    if (q == UINT32_MAX || !touching_[q]) continue;
    new_touching[m] = 1;
    for (int c = 0; c < 3; ++c) new_spring[3 * m + c] = spring_[3 * q + c];
  }
  spring_.swap(new_spring);
  touching_.swap(new_touching);
  inner_to_outer_.swap(chosen);

  std::fill(slot_of.begin(), slot_of.end(), UINT32_MAX);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t m = 0; m < n_pairs; ++m) slot_of[inner_to_outer_[m]] = static_cast<std::uint32_t>(m);
  select_gather(outer_gather_start_, outer_gather_, slot_of, n, parallel, gather_start_, gather_);
  gather_touching_.resize(gather_.size());
  touching_entries_.assign(n, 0);
  stale_entries_.assign(n, 1);
  closed_.swap(closed);
  position_at_build_ = p.position;
  last_build_step_ = step;
}

void PairLists::build_gather_lists(const Particles& p, std::size_t owned) {
  const std::size_t n = p.size();
  outer_gather_start_.assign(n + 1, 0);
  for (const auto& pr : outer_pairs_) {
    ++outer_gather_start_[pr.i + 1];
    ++outer_gather_start_[pr.j + 1];
  }
  for (std::size_t k = 0; k < n; ++k) outer_gather_start_[k + 1] += outer_gather_start_[k];
  outer_gather_.resize(outer_gather_start_[n]);
  std::vector<std::uint32_t> fill(outer_gather_start_.begin(), outer_gather_start_.end() - 1);
  for (std::uint32_t s = 0; s < outer_pairs_.size(); ++s) {
    outer_gather_[fill[outer_pairs_[s].i]++] = {s, 0};
    outer_gather_[fill[outer_pairs_[s].j]++] = {s, 1};
  }
  // ghosts' lists are never gathered: only the owned ones need the fixed order
#pragma omp parallel for schedule(static) if (owned > kParallelMin)
  for (std::size_t k = 0; k < owned; ++k) {
    auto partner = [&](const GatherEntry& e) {
      return p.id[e.is_j ? outer_pairs_[e.slot].i : outer_pairs_[e.slot].j];
    };
    std::sort(outer_gather_.begin() + outer_gather_start_[k],
              outer_gather_.begin() + outer_gather_start_[k + 1],
              [&](const GatherEntry& a, const GatherEntry& b) { return partner(a) < partner(b); });
  }
}

std::vector<double> PairLists::pair_costs() const {
  std::vector<double> cost(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) cost[k] = closed_[k] ? 5.0 : 1.0;
  return cost;
}

std::vector<double> PairLists::particle_costs(const Particles& p, std::size_t owned) const {
  std::vector<double> cost(owned, 0.0);
#pragma omp parallel for schedule(static) if (owned > kParallelMin)
  for (std::size_t k = 0; k < owned; ++k) {
    if (p.frozen[k]) {
      cost[k] = 0.1;
      continue;
    }
    // the gather reads only the touching entries (and all of them when a list is refilled)
    double c = 2.0;
    for (std::uint32_t q = gather_start_[k]; q < gather_start_[k + 1]; ++q)
      c += closed_[gather_[q].slot] ? 1.0 : 0.0;
    cost[k] = c;
  }
  return cost;
}

bool PairLists::moved_past_half_skin(const Particles& p, std::size_t owned, const Box& box) const {
  if (!valid_) return false;
  const SkinCheck skin(box, inner_skin_);
  int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if (owned > kParallelMin)
  for (std::size_t k = 0; k < owned; ++k) moved |= skin.moved_past(p.position[k], position_at_build_[k]);
  return moved != 0;
}

bool PairLists::moved_past_outer(const Particles& p, std::size_t owned, const Box& box) const {
  // The outer list holds every pair a new inner list needs while no particle has moved
  // more than (outer_skin - inner_skin)/2 since the outer build (a pair then closer than
  // r_i + r_j + inner_skin was closer than r_i + r_j + skin at that build).
  const double allowed = 0.5 * (outer_skin_ - inner_skin_) * (1.0 - 1e-9);
  const SkinCheck far(box, 2.0 * std::max(allowed, 0.0));
  int outer = 0;
#pragma omp parallel for schedule(static) reduction(| : outer) if (owned > kParallelMin)
  for (std::size_t k = 0; k < owned; ++k)
    outer |= far.moved_past(p.position[k], position_at_outer_build_[k]);
  return outer != 0;
}

void PairLists::adapt_inner_skin(std::uint64_t step, double ceiling) {
  const std::uint64_t interval = step - last_build_step_;
  if (interval < 50) inner_skin_ *= 1.4;
  if (interval > 200) inner_skin_ = std::max(outer_skin_ / 64, inner_skin_ / 1.4);
  inner_skin_ = std::min(inner_skin_, std::min(ceiling, outer_skin_));
}

PairList PairLists::pair_view() {
  return {.pairs = pairs_.data(),
          .size = pairs_.size(),
          .interior = interior_,
          .spring = spring_.data(),
          .touching = touching_.data(),
          .slot = slots_.data(),
          .offsets = batched_available_ ? pair_offsets_.data() : nullptr,
          .reach_sq = batched_available_ ? reach_sq_.data() : nullptr};
}

PairLists::GatherView PairLists::gather_view() {
  return {gather_start_.data(),      gather_.data(),         gather_touching_.data(),
          touching_entries_.data(), stale_entries_.data(), touching_.data(),
          slots_.data()};
}

void PairLists::collect_springs(const Particles& p, std::size_t owned,
                                std::vector<PairHistory>& out) const {
  out.clear();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!touching_[k]) continue;
    const auto& pr = pairs_[k];
    PairHistory h;
    const double* hk = &spring_[3 * k];
    const bool flip = p.id[pr.i] > p.id[pr.j];
    // Over ranks, the owner of the lower id reports the pair (once; the copy on the other
    // side has the same bits). Alone, every particle is owned.
    if ((flip ? pr.j : pr.i) >= owned) continue;
    h.id_a = flip ? p.id[pr.j] : p.id[pr.i];
    h.id_b = flip ? p.id[pr.i] : p.id[pr.j];
    h.displacement = flip ? Vec3(-hk[0], -hk[1], -hk[2]) : Vec3(hk[0], hk[1], hk[2]);
    out.push_back(h);
  }
  std::sort(out.begin(), out.end(), id_pair_less);
}

std::size_t PairLists::split_touching(std::size_t owned) const {
  std::size_t split = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    split += touching_[k] && (pairs_[k].i >= owned || pairs_[k].j >= owned);
  return split;
}

}  // namespace chute::core
