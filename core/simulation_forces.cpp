// The force computation: the Verlet list and its rebuild, the pair kernel over the list,
// and the gather that sums each particle's contacts in a fixed order.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <memory>
#include <numeric>

#include "core/candidate_scan.hpp"
#include "core/contact_batch.hpp"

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

  if (distributed()) {
    redistribute();
  } else {
    // Re-sort particles in memory for locality. Free for determinism: nothing below
    // depends on memory order except speed.
    const std::vector<std::size_t> order = neighbors.spatial_order(p, box);
    p.permute(order);
    auto reorder = [&](std::vector<double>& v) {
      std::vector<double> out(v.size());
      for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
      v.swap(out);
    };
    reorder(dtf_over_m);
    reorder(dtf_rot_over_i);
    n_own = p.size();
  }
  index_ids();

  neighbors.build(p, box, params.skin, n_own);
  const auto& cand = neighbors.pairs();
  pairs.resize(cand.size());
  history.assign(3 * cand.size(), 0.0);
  touching.assign(cand.size(), 0);
  slots.resize(cand.size());
  for (std::size_t k = 0; k < cand.size(); ++k) {
    // Every pair in one canonical orientation, lower id first: a pair split over two
    // ranks is then evaluated on both from the same inputs in the same order. (The
    // kernel's result only changes sign with the orientation, exactly, so this is also
    // what a single process computed before.)
    const bool lower_first = p.id[cand[k].i] < p.id[cand[k].j];
    const std::uint32_t i = lower_first ? cand[k].i : cand[k].j;
    const std::uint32_t j = lower_first ? cand[k].j : cand[k].i;
    pairs[k] = {i, j, p.radius[i] + p.radius[j], eta_for(i, j)};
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
  // The batched distance test gathers positions by 32-bit index (3 per particle).
  batched_available = p.size() <= static_cast<std::size_t>(INT32_MAX / 3);
  pair_offsets.assign(batched_available ? 2 * pairs.size() : 0, 0);
  reach_sq.assign(batched_available ? pairs.size() : 0, 0.0);
  for (std::size_t k = 0; batched_available && k < pairs.size(); ++k) {
    pair_offsets[2 * k] = static_cast<std::int32_t>(3 * pairs[k].i);
    pair_offsets[2 * k + 1] = static_cast<std::int32_t>(3 * pairs[k].j);
    reach_sq[k] = pairs[k].radsum * pairs[k].radsum;
  }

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

  build_gather_lists();
  gather_touching.resize(gather.size());
  touching_entries.assign(p.size(), 0);
  stale_entries.assign(p.size(), 1);
  split_work();
  tuner = PairKernelTuner{};
  position_at_build = p.position;
  list_valid = true;
  ++stats.neighbor_builds;
  stats.candidate_pairs = pairs.size();
}

void Simulation::Impl::build_gather_lists() {
  const std::size_t n = p.size();
  gather_start.assign(n + 1, 0);
  for (const auto& pr : pairs) {
    ++gather_start[pr.i + 1];
    ++gather_start[pr.j + 1];
  }
  for (std::size_t k = 0; k < n; ++k) gather_start[k + 1] += gather_start[k];
  gather.resize(gather_start[n]);
  std::vector<std::uint32_t> fill(gather_start.begin(), gather_start.end() - 1);
  for (std::uint32_t s = 0; s < pairs.size(); ++s) {
    gather[fill[pairs[s].i]++] = {s, 0};
    gather[fill[pairs[s].j]++] = {s, 1};
  }
  // ghosts' lists are never gathered: only the owned ones need the fixed order
#pragma omp parallel for schedule(static) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k) {
    auto partner = [&](const GatherEntry& e) {
      return p.id[e.is_j ? pairs[e.slot].i : pairs[e.slot].j];
    };
    std::sort(gather.begin() + gather_start[k], gather.begin() + gather_start[k + 1],
              [&](const GatherEntry& a, const GatherEntry& b) { return partner(a) < partner(b); });
  }
}

void Simulation::Impl::split_work() {
  const PeriodicSeparation separation(box);
  std::vector<double> cost(pairs.size());
  std::vector<std::uint8_t> closed(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    double d[3];
    const double rsq = separation(p.position[pairs[k].i], p.position[pairs[k].j], d);
    closed[k] = rsq < pairs[k].radsum * pairs[k].radsum;
    cost[k] = closed[k] ? 5.0 : 1.0;
  }
  pair_split.assign(cost);
  cost.assign(n_own, 0.0);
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
  for (std::size_t k = 0; k < n_own; ++k) cost[k] = p.frozen[k] ? 0.1 : 1.0;
  kick_split.assign(cost);
}

bool Simulation::Impl::moved_past_half_skin() const {
  if (!list_valid) return false;
  const SkinCheck skin(box, params.skin);
  int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if (n_own > kParallelMin)
  for (std::size_t k = 0; k < n_own; ++k) moved |= skin.moved_past(p.position[k], position_at_build[k]);
  return moved != 0;
}

bool Simulation::Impl::list_needs_rebuild(bool moved) const {
  if (!list_valid) return true;
  // Over ranks every rank rebuilds when any one must: an exact maximum of a flag, so the
  // schedule is a function of the whole state, the same for every rank count.
  if (distributed()) return comm->max(static_cast<std::uint64_t>(moved)) != 0;
  return moved;
}

void Simulation::Impl::evaluate_pairs(bool setup) {
  bool batched = params.pair_kernel == PairKernel::batched;
  const bool tuning = params.pair_kernel == PairKernel::automatic &&
                      tuner.evaluations <= PairKernelTuner::kTimedSteps;
  if (params.pair_kernel == PairKernel::automatic)
    batched = tuning ? tuner.evaluations % 2 == 0 : tuner.batched;
  batched = batched && batched_available;
  const std::size_t team = static_cast<std::size_t>(omp_get_max_threads());
  while (pair_scratch.size() < team) pair_scratch.push_back(std::make_unique<PairScratch>());
  for (auto& s : pair_scratch) s->changed.clear();
  const auto t0 = std::chrono::steady_clock::now();
  stats.touching_pairs = batched ? evaluate_pairs_batched(setup) : evaluate_pairs_fused(setup);
  stats.batched_pairs = batched;
  if (tuning) {
    // each path's fastest evaluation: the one least disturbed by anything else running
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (tuner.evaluations > 0) tuner.seconds[batched] = std::min(tuner.seconds[batched], s);
    if (++tuner.evaluations > PairKernelTuner::kTimedSteps)
      tuner.batched = tuner.seconds[1] < tuner.seconds[0];
  }
  mark_stale_entries();
}

void Simulation::Impl::mark_stale_entries() {
  for (const auto& s : pair_scratch)
    for (const std::uint32_t k : s->changed) stale_entries[pairs[k].i] = stale_entries[pairs[k].j] = 1;
}

void Simulation::Impl::refill_touching_entries(std::size_t k) {
  std::uint32_t n = 0;
  GatherEntry* out = gather_touching.data() + gather_start[k];
  for (std::uint32_t q = gather_start[k]; q < gather_start[k + 1]; ++q)
    if (touching[gather[q].slot]) out[n++] = gather[q];
  touching_entries[k] = n;
  stale_entries[k] = 0;
}

std::size_t Simulation::Impl::evaluate_pairs_fused(bool setup) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (pairs.size() > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const RelativeMotion relative_motion(p);
    const ContactCoefficients c = coef;
    const Vec3* x = p.position.data();
    const PairRecord* pair = pairs.data();
    double* spring = history.data();
    ContactResult* slot = slots.data();
    const ContactFlags flags{touching.data(), spring, &pair_scratch[omp_get_thread_num()]->changed};
    const auto [first, last] = pair_split.range(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t k = first; k < last; ++k) {
      const PairRecord& pr = pair[k];
      const std::uint32_t i = pr.i, j = pr.j;
      double d[3];
      const double rsq = separation(x[i], x[j], d);
      // NaN counts as touching. (The flag's update is written once per side of the branch,
      // so that each is compiled for a known side: one shared update cost 5 % more
      // instructions in this loop.)
      if (rsq >= pr.radsum * pr.radsum) {
        flags.update(k, false);
        continue;
      }
      flags.update(k, true);
      ++touching_count;
      double vr[3], wr[3];
      relative_motion(i, j, vr, wr);
      evaluate_contact(c, d, rsq, pr.radsum, vr, wr, pr.eta_n, spring + 3 * k, setup, slot[k]);
    }
  }
  return touching_count;
}

std::size_t Simulation::Impl::evaluate_pairs_batched(bool setup) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (pairs.size() > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const RelativeMotion relative_motion(p);
    const ContactCoefficients c = coef;
    const PairRecord* pair = pairs.data();
    double* spring = history.data();
    ContactResult* slot = slots.data();
    PairScratch& scratch = *pair_scratch[omp_get_thread_num()];
    ContactBatch& b = scratch.batch;
    // positions as three doubles per particle (Vec3 is exactly that: core/kick_drift.hpp)
    const CandidateScan scan{reinterpret_cast<const double*>(p.position.data()),
                             pair_offsets.data(), reach_sq.data(), separation,
                             ContactFlags{touching.data(), spring, &scratch.changed}};
    const auto [first, last] = pair_split.range(omp_get_thread_num(), omp_get_num_threads());
    // Per block of candidates: test every distance and list the touching pairs,
    // branch-free (which candidates touch is random to a branch predictor); copy the listed
    // pairs' inputs into lanes, evaluate their contact law four at a time, write their
    // springs and results back.
    constexpr std::size_t kBlock = ContactBatch::kCapacity;
    std::uint32_t listed[kBlock];
    for (std::size_t block = first; block < last; block += kBlock) {
      const std::size_t block_end = std::min(last, block + kBlock);
      const std::size_t n = scan_candidates(scan, block, block_end, b, listed);
      touching_count += n;
      for (std::size_t m = 0; m < n; ++m) {
        const std::uint32_t k = listed[m];
        const PairRecord& pr = pair[k];
        b.radsum[m] = pr.radsum;
        b.eta_n[m] = pr.eta_n;
        double vr[3], wr[3];
        relative_motion(pr.i, pr.j, vr, wr);
        b.vr0[m] = vr[0], b.vr1[m] = vr[1], b.vr2[m] = vr[2];
        b.wr0[m] = wr[0], b.wr1[m] = wr[1], b.wr2[m] = wr[2];
        const double* h = spring + 3 * k;
        b.h0[m] = h[0], b.h1[m] = h[1], b.h2[m] = h[2];
      }
      const std::size_t lanes = ContactBatch::kLanes;
      evaluate_contact_batch(c, b, (n + lanes - 1) / lanes * lanes, setup);
      for (std::size_t m = 0; m < n; ++m) {
        const std::uint32_t k = listed[m];
        double* h = spring + 3 * k;
        h[0] = b.h0[m], h[1] = b.h1[m], h[2] = b.h2[m];
        ContactResult& out = slot[k];
        out.f[0] = b.f0[m], out.f[1] = b.f1[m], out.f[2] = b.f2[m];
        out.tor[0] = b.t0[m], out.tor[1] = b.t1[m], out.tor[2] = b.t2[m];
        out.half_overlap = b.half_overlap[m];
      }
    }
  }
  return touching_count;
}

void Simulation::Impl::gather_forces(bool setup) {
  const Vec3 g = params.gravity;
  const bool has_wall = params.wall_z.has_value();
  const double wall_z = has_wall ? *params.wall_z : 0.0;
#pragma omp parallel if (gather_split.size() > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a store
    const ParticleArrays a(p, dtf_over_m, dtf_rot_over_i);
    const std::uint32_t* start = gather_start.data();
    const GatherEntry* entry = gather_touching.data();
    const std::uint32_t* count = touching_entries.data();
    const std::uint8_t* stale = stale_entries.data();
    const ContactResult* slot = slots.data();
    const auto [first, last] = gather_split.range(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t k = first; k < last; ++k) {
      if (a.frozen[k]) {
        a.f[k].setZero();
        a.t[k].setZero();
        continue;
      }
      double f0 = 0, f1 = 0, f2 = 0, t0 = 0, t1 = 0, t2 = 0;
      const double rk = a.radius[k];
      // The contact's torque on k acts at the contact point, rk - overlap/2 from its centre.
      auto add_torque = [&](const ContactResult& c) {
        const double arm = rk - c.half_overlap;
        t0 -= arm * c.tor[0];
        t1 -= arm * c.tor[1];
        t2 -= arm * c.tor[2];
      };
      if (stale[k]) refill_touching_entries(k);
      for (std::uint32_t q = start[k], end = start[k] + count[k]; q < end; ++q) {
        const GatherEntry e = entry[q];
        const ContactResult& c = slot[e.slot];
        if (e.is_j) {
          f0 -= c.f[0];
          f1 -= c.f[1];
          f2 -= c.f[2];
        } else {
          f0 += c.f[0];
          f1 += c.f[1];
          f2 += c.f[2];
        }
        add_torque(c);
      }
      if (has_wall) {
        const double dz = a.x[k].z() - wall_z;
        double* h = wall_history[k].data();
        if (dz < rk) {
          wall_touching[k] = 1;
          const double d[3] = {0.0, 0.0, dz};
          const Vec3& vk = a.v[k];
          const Vec3& wk = a.w[k];
          const double vr[3] = {vk.x(), vk.y(), vk.z()};
          const double wr[3] = {rk * wk.x(), rk * wk.y(), rk * wk.z()};
          const double eta = coef.damping_factor * std::sqrt(a.mass[k] * coef.k_n);
          ContactResult c;
          evaluate_contact(coef, d, dz * dz, rk, vr, wr, eta, h, setup, c);
          f0 += c.f[0];
          f1 += c.f[1];
          f2 += c.f[2];
          add_torque(c);
        } else if (wall_touching[k]) {
          // it opened: its spring is forgotten (an open one is already zero)
          wall_touching[k] = 0;
          h[0] = h[1] = h[2] = 0.0;
        }
      }
      const double m = a.mass[k];
      a.f[k] = Vec3(f0 + m * g.x(), f1 + m * g.y(), f2 + m * g.z());
      a.t[k] = Vec3(t0, t1, t2);
    }
  }
}

void Simulation::Impl::compute_forces(bool setup, bool moved, PhaseClock& clock) {
  if (list_needs_rebuild(moved))
    rebuild();
  else if (distributed())
    update_ghosts();
  clock.lap(&SimulationStats::PhaseSeconds::neighbor);
  evaluate_pairs(setup);
  clock.lap(&SimulationStats::PhaseSeconds::pairs);
  gather_forces(setup);
  clock.lap(&SimulationStats::PhaseSeconds::gather);
}

}  // namespace chute::core
