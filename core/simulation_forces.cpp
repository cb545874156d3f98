// The force computation: the pair kernel over the neighbour list (core/simulation_lists.cpp)
// and the gather that sums each particle's contacts in a fixed order.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <memory>

#include "core/candidate_scan.hpp"
#include "core/contact_batch.hpp"
#include "core/lane_io.hpp"

namespace chute::core {

void Simulation::Impl::evaluate_pairs(bool setup, bool halo_in_flight) {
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
  pair_split.prepare(pairs.size() > kParallelMin ? static_cast<int>(team) : 1);
  const auto run = [&](std::size_t lo, std::size_t hi) {
    return batched ? evaluate_pairs_batched(setup, lo, hi) : evaluate_pairs_fused(setup, lo, hi);
  };
  std::size_t touching_count = 0;
  double waited = 0.0;  // for the ghost update, not part of the path's time
  if (halo_in_flight) {
    for (int c = 0; c < kOverlapChunks; ++c) {
      touching_count += run(interior_pairs * c / kOverlapChunks,
                            interior_pairs * (c + 1) / kOverlapChunks);
      comm->progress_exchange_peers();
    }
    const auto w0 = std::chrono::steady_clock::now();
    finish_ghost_update();
    waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    touching_count += run(interior_pairs, pairs.size());
  } else {
    touching_count = run(0, pairs.size());
  }
  stats.touching_pairs = touching_count;
  pair_split.learn();
  stats.batched_pairs = batched;
  if (tuning) {
    // each path's fastest evaluation: the one least disturbed by anything else running
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - waited;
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

std::size_t Simulation::Impl::evaluate_pairs_fused(bool setup, std::size_t lo, std::size_t hi) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (pairs.size() > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const LaneIO io = lane_io();
    const ContactCoefficients c = coef;
    const Vec3* x = p.position.data();
    const PairRecord* pair = io.pair;
    double* spring = io.spring;
    ContactResult* slot = io.slot;
    const ContactFlags flags{touching.data(), spring, &pair_scratch[omp_get_thread_num()]->changed};
    const ThreadTimer timer(pair_split);
    const auto [first, last] =
        pair_split.range_within(omp_get_thread_num(), omp_get_num_threads(), lo, hi);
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
      relative_motion(io, i, j, vr, wr);
      evaluate_contact(c, d, rsq, pr.radsum, vr, wr, pr.eta_n, spring + 3 * k, setup, slot[k]);
    }
  }
  return touching_count;
}

std::size_t Simulation::Impl::evaluate_pairs_batched(bool setup, std::size_t lo,
                                                     std::size_t hi) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (pairs.size() > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const LaneIO io = lane_io();
    const ContactCoefficients c = coef;
    double* spring = io.spring;
    PairScratch& scratch = *pair_scratch[omp_get_thread_num()];
    ContactBatch& b = scratch.batch;
    // positions as three doubles per particle (Vec3 is exactly that: core/kick_drift.hpp)
    const CandidateScan scan{reinterpret_cast<const double*>(p.position.data()),
                             pair_offsets.data(), reach_sq.data(), separation,
                             ContactFlags{touching.data(), spring, &scratch.changed}};
    const ThreadTimer timer(pair_split);
    const auto [first, last] =
        pair_split.range_within(omp_get_thread_num(), omp_get_num_threads(), lo, hi);
    // Per block of candidates: test every distance and list the touching pairs,
    // branch-free (which candidates touch is random to a branch predictor); copy the listed
    // pairs' inputs into lanes, evaluate their contact law a vector of lanes at a time,
    // write their springs and results back.
    constexpr std::size_t kBlock = ContactBatch::kCapacity;
    std::uint32_t listed[kBlock];
    for (std::size_t block = first; block < last; block += kBlock) {
      const std::size_t block_end = std::min(last, block + kBlock);
      const std::size_t n = scan_candidates(scan, block, block_end, b, listed);
      touching_count += n;
      fill_lanes(io, listed, n, b);
      const std::size_t lanes = ContactBatch::kLanes;
      evaluate_contact_batch(c, b, (n + lanes - 1) / lanes * lanes, setup);
      drain_lanes(io, listed, n, b);
    }
  }
  return touching_count;
}

void Simulation::Impl::gather_forces(bool setup) {
  const ContactGather g{.a = integrator.arrays(p),
                        .start = gather_start.data(),
                        .entries = gather.data(),
                        .touching_entries = gather_touching.data(),
                        .count = touching_entries.data(),
                        .stale = stale_entries.data(),
                        .touching = touching.data(),
                        .slot = slots.data(),
                        .wall_spring = wall_history.data(),
                        .wall_on = wall_touching.data(),
                        .coef = coef,
                        .has_wall = params.wall_z.has_value(),
                        .wall_z = params.wall_z.value_or(0.0),
                        .gx = params.gravity.x(),
                        .gy = params.gravity.y(),
                        .gz = params.gravity.z(),
                        .setup = setup};
  const bool parallel = gather_split.size() > kParallelMin;
  gather_split.prepare(parallel ? omp_get_max_threads() : 1);
#pragma omp parallel if (parallel)
  {
    const ThreadTimer timer(gather_split);
    const auto [first, last] = gather_split.range(omp_get_thread_num(), omp_get_num_threads());
    gather_contacts(g, first, last);
  }
  gather_split.learn();
}

void Simulation::Impl::compute_forces(bool setup, bool moved, PhaseClock& clock) {
  const ListUpdate update = list_update(moved);
  // Over ranks on an unchanged list, the ghost update travels while the interior pairs
  // are evaluated (its wait then counts in the pair phase's time); a list built anew needs
  // the ghosts' positions first.
  const bool overlap = halo_overlap && distributed() && update == ListUpdate::none;
  stats.overlapped_updates += overlap;
  if (update == ListUpdate::outer) {
    rebuild();
  } else if (overlap) {
    begin_ghost_update();
  } else {
    if (distributed()) update_ghosts();
    if (update == ListUpdate::inner) build_inner();
  }
  clock.lap(&SimulationStats::PhaseSeconds::neighbor);
  evaluate_pairs(setup, overlap);
  clock.lap(&SimulationStats::PhaseSeconds::pairs);
  gather_forces(setup);
  clock.lap(&SimulationStats::PhaseSeconds::gather);
}

}  // namespace chute::core
