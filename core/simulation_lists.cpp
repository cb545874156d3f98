// The neighbour lists: an outer Verlet list of every pair within the skin, rebuilt (with
// the particles re-sorted in memory, or over ranks redistributed) when some particle has
// moved half the skin; and the list the steps use, chosen from the outer one with a
// thinner, self-tuning skin and rebuilt from it, cheaply, when some particle has moved
// half of that. Neither list changes a bit of the trajectory: the forces are summed over
// the touching pairs in partner-id order, whichever list holds them.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace chute::core {

void Simulation::Impl::index_ids() {
  index_of_id_order.resize(n_own);
  std::iota(index_of_id_order.begin(), index_of_id_order.end(), 0u);
  std::sort(index_of_id_order.begin(), index_of_id_order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
}

void Simulation::Impl::collect_histories(std::vector<PairHistory>& pair_out,
                                         std::vector<WallHistory>& wall_out) const {
  if (!list_valid) {
    pair_out = pending_pairs;
    wall_out = pending_wall;
    return;
  }
  pair_out.clear();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!touching[k]) continue;
    const auto& pr = pairs[k];
    PairHistory h;
    const double* hk = &history[3 * k];
    const bool flip = p.id[pr.i] > p.id[pr.j];
    // Over ranks, the owner of the lower id reports the pair (once; the copy on the other
    // side has the same bits). Alone, every particle is owned.
    if ((flip ? pr.j : pr.i) >= n_own) continue;
    h.id_a = flip ? p.id[pr.j] : p.id[pr.i];
    h.id_b = flip ? p.id[pr.i] : p.id[pr.j];
    h.displacement = flip ? Vec3(-hk[0], -hk[1], -hk[2]) : Vec3(hk[0], hk[1], hk[2]);
    pair_out.push_back(h);
  }
  std::sort(pair_out.begin(), pair_out.end(), id_pair_less);
  wall_out.clear();
  for (std::size_t k = 0; k < n_own; ++k)
    if (wall_touching[k]) wall_out.push_back({p.id[k], wall_history[k]});
  std::sort(wall_out.begin(), wall_out.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
}

void Simulation::Impl::rebuild() {
  if (list_valid) collect_histories(pending_pairs, pending_wall);
  if (!(inner_skin > 0.0) || inner_skin > params.skin) inner_skin = params.skin / 16;

  if (distributed()) {
    redistribute();
  } else {
    // Re-sort particles in memory for locality. Free for determinism: nothing below
    // depends on memory order except speed.
    const std::vector<std::size_t> order = neighbors.spatial_order(p, box);
    p.permute(order);
    integrator.permute(order);
    n_own = p.size();
  }
  index_ids();

  neighbors.build(p, box, params.skin, n_own, bin_origin());
  const auto& cand = neighbors.pairs();
  outer_pairs.resize(cand.size());
  history.assign(3 * cand.size(), 0.0);
  touching.assign(cand.size(), 0);
  // each pair's own record, spring and flag: any thread may take any pair
#pragma omp parallel for schedule(static) if (cand.size() > kParallelMin)
  for (std::size_t k = 0; k < cand.size(); ++k) {
    // Every pair in one canonical orientation, lower id first: a pair split over two
    // ranks is then evaluated on both from the same inputs in the same order. (The
    // kernel's result only changes sign with the orientation, exactly, so this is also
    // what a single process computed before.)
    const bool lower_first = p.id[cand[k].i] < p.id[cand[k].j];
    const std::uint32_t i = lower_first ? cand[k].i : cand[k].j;
    const std::uint32_t j = lower_first ? cand[k].j : cand[k].i;
    outer_pairs[k] = {i, j, p.radius[i] + p.radius[j], eta_for(i, j)};
    if (pending_pairs.empty()) continue;
    const bool flip = p.id[i] > p.id[j];
    PairHistory key;
    key.id_a = flip ? p.id[j] : p.id[i];
    key.id_b = flip ? p.id[i] : p.id[j];
    auto it = std::lower_bound(pending_pairs.begin(), pending_pairs.end(), key, id_pair_less);
    if (it != pending_pairs.end() && it->id_a == key.id_a && it->id_b == key.id_b) {
      const Vec3 d = flip ? Vec3(-it->displacement) : it->displacement;
      history[3 * k] = d.x();
      history[3 * k + 1] = d.y();
      history[3 * k + 2] = d.z();
      touching[k] = 1;
    }
  }
  pending_pairs.clear();

  wall_history.assign(p.size(), Vec3::Zero());
  wall_touching.assign(p.size(), 0);
  for (std::size_t k = 0; k < n_own && !pending_wall.empty(); ++k) {
    auto it = std::lower_bound(pending_wall.begin(), pending_wall.end(), p.id[k],
                               [](const WallHistory& w, std::uint64_t id) { return w.id < id; });
    if (it != pending_wall.end() && it->id == p.id[k]) {
      wall_history[k] = it->displacement;
      wall_touching[k] = 1;
    }
  }
  pending_wall.clear();

  // The outer list: every pair within the skin, with its per-particle lists in partner-id
  // order. The list the steps use is chosen from it (build_inner), starting from all of it:
  // the springs and flags above are the outer pairs'.
  build_gather_lists();
  inner_to_outer.resize(outer_pairs.size());
  std::iota(inner_to_outer.begin(), inner_to_outer.end(), 0u);
  position_at_outer_build = p.position;
  outer_skin = params.skin;
  pair_phase.restart_tuning();
  list_valid = true;
  ++stats.neighbor_builds;
  build_inner();
}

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

void Simulation::Impl::build_inner() {
  const std::size_t n_outer = outer_pairs.size();
  const bool parallel = n_outer > kParallelMin;
  // Each outer pair's index in the current list (none: UINT32_MAX).
  std::vector<std::uint32_t> slot_of(n_outer, UINT32_MAX);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t q = 0; q < inner_to_outer.size(); ++q)
    slot_of[inner_to_outer[q]] = static_cast<std::uint32_t>(q);

  std::vector<std::uint8_t> closed_outer;
  std::vector<std::uint32_t> chosen =
      pairs_within(outer_pairs, p.position, PeriodicSeparation(box), inner_skin, parallel,
                   closed_outer);
  const std::size_t n_pairs = chosen.size();
  // Over ranks, the pairs with no ghost first (evaluated while the ghost update travels),
  // each part in its order above.
  interior_pairs = n_pairs;
  if (distributed()) {
    const auto ghost_free = [&](std::uint32_t o) {
      return outer_pairs[o].i < n_own && outer_pairs[o].j < n_own;
    };
    interior_pairs = static_cast<std::size_t>(
        std::stable_partition(chosen.begin(), chosen.end(), ghost_free) - chosen.begin());
  }
  std::vector<std::uint8_t> closed(n_pairs);

  // Springs and flags carried from the current list by outer index. A pair left out is
  // farther apart than it can touch: its spring is forgotten, as the pair phase would.
  std::vector<double> new_history(3 * n_pairs, 0.0);
  std::vector<std::uint8_t> new_touching(n_pairs, 0);
  pairs.resize(n_pairs);
  slots.resize(n_pairs);
  // The batched distance test gathers positions by 32-bit index (3 per particle).
  const std::size_t n = p.size();
  batched_available = n <= static_cast<std::size_t>(INT32_MAX / 3);
  pair_offsets.resize(batched_available ? 2 * n_pairs : 0);
  reach_sq.resize(batched_available ? n_pairs : 0);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t m = 0; m < n_pairs; ++m) {
    const PairRecord& pr = pairs[m] = outer_pairs[chosen[m]];
    closed[m] = closed_outer[chosen[m]];
    if (batched_available) {
      pair_offsets[2 * m] = static_cast<std::int32_t>(3 * pr.i);
      pair_offsets[2 * m + 1] = static_cast<std::int32_t>(3 * pr.j);
      reach_sq[m] = pr.radsum * pr.radsum;
    }
    const std::uint32_t q = slot_of[chosen[m]];
    if (q == UINT32_MAX || !touching[q]) continue;
    new_touching[m] = 1;
    for (int c = 0; c < 3; ++c) new_history[3 * m + c] = history[3 * q + c];
  }
  history.swap(new_history);
  touching.swap(new_touching);
  inner_to_outer.swap(chosen);

  std::fill(slot_of.begin(), slot_of.end(), UINT32_MAX);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t m = 0; m < n_pairs; ++m) slot_of[inner_to_outer[m]] = static_cast<std::uint32_t>(m);
  select_gather(outer_gather_start, outer_gather, slot_of, n, parallel, gather_start, gather);
  gather_touching.resize(gather.size());
  touching_entries.assign(n, 0);
  stale_entries.assign(n, 1);
  split_work(closed);
  position_at_build = p.position;
  last_list_step = step;
  ++stats.inner_builds;
  stats.candidate_pairs = n_pairs;
  stats.interior_pairs = interior_pairs;
  stats.inner_skin = inner_skin;
}

void Simulation::Impl::build_gather_lists() {
  const std::size_t n = p.size();
  outer_gather_start.assign(n + 1, 0);
  for (const auto& pr : outer_pairs) {
    ++outer_gather_start[pr.i + 1];
    ++outer_gather_start[pr.j + 1];
  }
  for (std::size_t k = 0; k < n; ++k) outer_gather_start[k + 1] += outer_gather_start[k];
  outer_gather.resize(outer_gather_start[n]);
  std::vector<std::uint32_t> fill(outer_gather_start.begin(), outer_gather_start.end() - 1);
  for (std::uint32_t s = 0; s < outer_pairs.size(); ++s) {
    outer_gather[fill[outer_pairs[s].i]++] = {s, 0};
    outer_gather[fill[outer_pairs[s].j]++] = {s, 1};
  }
  // ghosts' lists are never gathered: only the owned ones need the fixed order
#pragma omp parallel for schedule(static) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k) {
    auto partner = [&](const GatherEntry& e) {
      return p.id[e.is_j ? outer_pairs[e.slot].i : outer_pairs[e.slot].j];
    };
    std::sort(outer_gather.begin() + outer_gather_start[k],
              outer_gather.begin() + outer_gather_start[k + 1],
              [&](const GatherEntry& a, const GatherEntry& b) { return partner(a) < partner(b); });
  }
}

void Simulation::Impl::split_work(const std::vector<std::uint8_t>& closed) {
  std::vector<double> cost(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) cost[k] = closed[k] ? 5.0 : 1.0;
  pair_phase.split().assign(cost);
  cost.assign(n_own, 0.0);
#pragma omp parallel for schedule(static) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k) {
    if (p.frozen[k]) {
      cost[k] = 0.1;
      continue;
    }
    // the gather reads only the touching entries (and all of them when a list is refilled)
    double c = 2.0;
    for (std::uint32_t q = gather_start[k]; q < gather_start[k + 1]; ++q)
      c += closed[gather[q].slot] ? 1.0 : 0.0;
    cost[k] = c;
  }
  gather_split.assign(cost);
  integrator.split().assign(cost);
}

bool Simulation::Impl::moved_past_half_skin() const {
  if (!list_valid) return false;
  const SkinCheck skin(box, inner_skin);
  int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k) moved |= skin.moved_past(p.position[k], position_at_build[k]);
  return moved != 0;
}

Simulation::Impl::ListUpdate Simulation::Impl::list_update(bool moved) {
  if (!list_valid) return ListUpdate::outer;
  // Over ranks every rank rebuilds when any one must: exact maxima of flags, so the
  // schedule is a function of the whole state, the same for every rank count.
  if (distributed()) moved = comm->max(static_cast<std::uint64_t>(moved)) != 0;
  if (!moved) return ListUpdate::none;
  adapt_inner_skin();
  // The outer list holds every pair a new inner list needs while no particle has moved
  // more than (outer_skin - inner_skin)/2 since the outer build (a pair then closer than
  // r_i + r_j + inner_skin was closer than r_i + r_j + skin at that build). The margin
  // covers the rounding of the distances.
  const double allowed = 0.5 * (outer_skin - inner_skin) * (1.0 - 1e-9);
  const SkinCheck far(box, 2.0 * std::max(allowed, 0.0));
  int outer = 0;
#pragma omp parallel for schedule(static) reduction(| : outer) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k)
    outer |= far.moved_past(p.position[k], position_at_outer_build[k]);
  if (distributed()) outer = comm->max(static_cast<std::uint64_t>(outer)) != 0;
  return outer ? ListUpdate::outer : ListUpdate::inner;
}

void Simulation::Impl::adapt_inner_skin() {
  // A rebuild of the inner list costs two to four steps; a thinner list makes every step
  // cheaper. Aim at 50-200 steps between rebuilds (25-100 made alpha = 8 2.7 % slower in
  // the benchmark's chute). The steps between them are the same on every rank, so every
  // rank picks the same skin.
  const std::uint64_t interval = step - last_list_step;
  if (interval < 50) inner_skin = std::min(outer_skin, 1.4 * inner_skin);
  if (interval > 200) inner_skin = std::max(outer_skin / 64, inner_skin / 1.4);
}

}  // namespace chute::core
