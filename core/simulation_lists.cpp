// When the pair lists (core/pair_lists.hpp) are rebuilt and what goes with it: before an
// outer build the histories are collected and the particles re-sorted in memory (or, over
// ranks, redistributed), after it the wall contacts are attached again; after every build
// the threads' splits are weighted by the new list. Over ranks every rank rebuilds when any
// one must.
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
  if (!lists.valid()) {
    pair_out = pending_pairs;
    wall_out = pending_wall;
    return;
  }
  lists.collect_springs(p, n_own, pair_out);
  wall_out.clear();
  for (std::size_t k = 0; k < n_own; ++k)
    if (wall_touching[k]) wall_out.push_back({p.id[k], wall_history[k]});
  std::sort(wall_out.begin(), wall_out.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
}

double Simulation::Impl::outer_skin_cap() const {
  if (distributed() || !params.adapt_skin) return params.skin;
  // The periodic side rule leaves 0.5 d over 2 r_max (core/periodic_box.hpp): each side
  // then spans two interaction ranges, 2 r_max + skin, and no image is a candidate twice.
  const double fits = 0.5 * std::min(box.lx, box.ly) - 2.0 * largest_radius;
  return std::max(params.skin, std::min(0.5, fits));
}

double Simulation::Impl::next_outer_skin() {
  if (!(outer_skin > 0.0)) return params.skin;  // the first build
  const std::uint64_t lasted = step - last_outer_build;
  double skin = outer_skin;
  if (lasted < 200) skin *= 1.4;
  if (lasted > 1000) skin /= 1.4;
  return std::clamp(skin, params.skin, outer_skin_cap());
}

double Simulation::Impl::inner_skin_ceiling() const {
  return outer_skin < outer_skin_cap() ? 0.5 * outer_skin : outer_skin;
}

void Simulation::Impl::rebuild() {
  outer_skin = next_outer_skin();
  if (lists.valid()) collect_histories(pending_pairs, pending_wall);
  lists.prepare_inner_skin(outer_skin);

  if (distributed()) {
    redistribute();
  } else {
    // Re-sort particles in memory for locality. Free for determinism: nothing below
    // depends on memory order except speed.
    const std::vector<std::size_t> order = lists.spatial_order(p, box);
    p.permute(order);
    integrator.permute(order);
    n_own = p.size();
  }
  index_ids();

  // Over ranks the pairs with a ghost go last in the inner list: the interior ones run
  // while the ghost update travels (compute_forces).
  lists.build_outer(p, n_own, box, outer_skin, bin_origin(), pending_pairs, coef,
                    distributed(), step);
  last_outer_build = step;
  stats.outer_skin = outer_skin;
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

  pair_phase.restart_tuning();
  ++stats.neighbor_builds;
  weigh_work();
}

void Simulation::Impl::build_inner() {
  lists.build_inner(p, n_own, box, distributed(), step);
  weigh_work();
}

void Simulation::Impl::weigh_work() {
  pair_phase.split().assign(lists.pair_costs());
  const std::vector<double> cost = lists.particle_costs(p, n_own);
  gather_split.assign(cost);
  integrator.split().assign(cost);
  ++stats.inner_builds;
  stats.candidate_pairs = lists.size();
  stats.interior_pairs = lists.interior();
  stats.inner_skin = lists.inner_skin();
}

Simulation::Impl::ListUpdate Simulation::Impl::list_update(bool moved) {
  if (!lists.valid()) return ListUpdate::outer;
  // Over ranks every rank rebuilds when any one must: exact maxima of flags, so the
  // schedule is a function of the whole state, the same for every rank count.
  if (distributed()) moved = comm->max(static_cast<std::uint64_t>(moved)) != 0;
  if (!moved) return ListUpdate::none;
  lists.adapt_inner_skin(step, inner_skin_ceiling());
  bool outer = lists.moved_past_outer(p, n_own, box);
  if (distributed()) outer = comm->max(static_cast<std::uint64_t>(outer)) != 0;
  return outer ? ListUpdate::outer : ListUpdate::inner;
}

}  // namespace chute::core
