// The force computation: the pair kernel over the neighbour list (core/simulation_lists.cpp)
// and the gather that sums each particle's contacts in a fixed order.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <cstring>
#include <memory>

#include "core/candidate_scan.hpp"
#include "core/contact_batch.hpp"
#include "core/lane_io.hpp"

namespace chute::core {

namespace {
// Two doubles in one register. Each lane's add, multiply and subtract is the scalar one,
// so a sum taken two components at a time has the scalar sums' bits.
using Pair2 = double __attribute__((vector_size(16)));
Pair2 load_pair(const double* p) {
  Pair2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace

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
    const LaneIO io = lane_io();
    const ContactCoefficients c = coef;
    const Vec3* x = p.position.data();
    const PairRecord* pair = io.pair;
    double* spring = io.spring;
    ContactResult* slot = io.slot;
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
      relative_motion(io, i, j, vr, wr);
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
    const LaneIO io = lane_io();
    const ContactCoefficients c = coef;
    double* spring = io.spring;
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
      fill_lanes(io, listed, n, b);
      const std::size_t lanes = ContactBatch::kLanes;
      evaluate_contact_batch(c, b, (n + lanes - 1) / lanes * lanes, setup);
      drain_lanes(io, listed, n, b);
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
    Vec3* wall_spring = wall_history.data();
    std::uint8_t* wall_on = wall_touching.data();
    const double gx = g.x(), gy = g.y(), gz = g.z();
    // An entry's force on its particle: the slot's on i, minus it on j. Multiplying by -1
    // and adding is subtracting, bit for bit, and costs no branch on the side, which is
    // random.
    static constexpr double kSide[2] = {1.0, -1.0};
    const auto [first, last] = gather_split.range(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t k = first; k < last; ++k) {
      if (a.frozen[k]) {
        a.f[k].setZero();
        a.t[k].setZero();
        continue;
      }
      if (stale[k]) refill_touching_entries(k);
      // x and y of each sum side by side in one register (Pair2), z alone.
      Pair2 fxy = {0.0, 0.0}, txy = {0.0, 0.0};
      double fz = 0.0, tz = 0.0;
      const double rk = a.radius[k];
      // The contact's force times `side`; its torque on k acts at the contact point,
      // rk - overlap/2 from its centre.
      auto add = [&](const ContactResult& c, double side) {
        fxy += side * load_pair(c.f);
        fz += side * c.f[2];
        const double arm = rk - c.half_overlap;
        txy -= arm * load_pair(c.tor);
        tz -= arm * c.tor[2];
      };
      const GatherEntry* e = entry + start[k];
      for (const GatherEntry* end = e + count[k]; e != end; ++e) add(slot[e->slot], kSide[e->is_j]);
      if (has_wall) {
        const double dz = a.x[k].z() - wall_z;
        double* h = wall_spring[k].data();
        if (dz < rk) {
          wall_on[k] = 1;
          const double d[3] = {0.0, 0.0, dz};
          const Vec3& vk = a.v[k];
          const Vec3& wk = a.w[k];
          const double vr[3] = {vk.x(), vk.y(), vk.z()};
          const double wr[3] = {rk * wk.x(), rk * wk.y(), rk * wk.z()};
          const double eta = coef.damping_factor * std::sqrt(a.mass[k] * coef.k_n);
          ContactResult c;
          evaluate_contact(coef, d, dz * dz, rk, vr, wr, eta, h, setup, c);
          add(c, 1.0);
        } else if (wall_on[k]) {
          // it opened: its spring is forgotten (an open one is already zero)
          wall_on[k] = 0;
          h[0] = h[1] = h[2] = 0.0;
        }
      }
      const double m = a.mass[k];
      a.f[k] = Vec3(fxy[0] + m * gx, fxy[1] + m * gy, fz + m * gz);
      a.t[k] = Vec3(txy[0], txy[1], tz);
    }
  }
}

void Simulation::Impl::compute_forces(bool setup, bool moved, PhaseClock& clock) {
  const ListUpdate update = list_update(moved);
  if (update == ListUpdate::outer) {
    rebuild();
  } else {
    if (distributed()) update_ghosts();
    if (update == ListUpdate::inner) build_inner();
  }
  clock.lap(&SimulationStats::PhaseSeconds::neighbor);
  evaluate_pairs(setup);
  clock.lap(&SimulationStats::PhaseSeconds::pairs);
  gather_forces(setup);
  clock.lap(&SimulationStats::PhaseSeconds::gather);
}

}  // namespace chute::core
