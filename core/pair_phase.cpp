#include "core/pair_phase.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>

#include "core/candidate_scan.hpp"
#include "core/lane_io.hpp"

namespace chute::core {
namespace {

LaneIO lane_io(const PairList& list, const Particles& p) {
  return {list.pairs, p.velocity.data(), p.angular_velocity.data(),
          p.radius.data(), list.spring, list.slot};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PairPhase::Outcome PairPhase::evaluate(const PairList& list, const Particles& p, const Box& box,
                                       const ContactCoefficients& coef, PairKernel kernel,
                                       bool setup, const HaloInFlight* halo) {
  bool use_batched = kernel == PairKernel::batched;
  const bool tuning =
      kernel == PairKernel::automatic && tuner_.evaluations <= Tuner::kTimedSteps;
  if (kernel == PairKernel::automatic)
    use_batched = tuning ? tuner_.evaluations % 2 == 0 : tuner_.batched;
  use_batched = use_batched && list.offsets != nullptr;
  const std::size_t team = static_cast<std::size_t>(omp_get_max_threads());
  while (scratch_.size() < team) scratch_.push_back(std::make_unique<Scratch>());
  for (auto& s : scratch_) s->changed.clear();
  const auto t0 = std::chrono::steady_clock::now();
  split_.prepare(list.size > kParallelMin ? static_cast<int>(team) : 1);
  const auto run = [&](std::size_t lo, std::size_t hi) {
    return use_batched ? batched(list, p, box, coef, setup, lo, hi)
                       : fused(list, p, box, coef, setup, lo, hi);
  };
  Outcome out;
  out.batched = use_batched;
  double waited = 0.0;  // for the ghost update, not part of the path's time
  if (halo) {
    for (int c = 0; c < HaloInFlight::kChunks; ++c) {
      out.touching += run(list.interior * c / HaloInFlight::kChunks,
                          list.interior * (c + 1) / HaloInFlight::kChunks);
      halo->progress();
    }
    const auto w0 = std::chrono::steady_clock::now();
    halo->finish();
    waited = seconds_since(w0);
    out.touching += run(list.interior, list.size);
  } else {
    out.touching = run(0, list.size);
  }
  split_.learn();
  if (tuning) {
    // each path's fastest evaluation: the one least disturbed by anything else running
    const double s = seconds_since(t0) - waited;
    if (tuner_.evaluations > 0) tuner_.seconds[use_batched] = std::min(tuner_.seconds[use_batched], s);
    if (++tuner_.evaluations > Tuner::kTimedSteps) tuner_.batched = tuner_.seconds[1] < tuner_.seconds[0];
  }
  return out;
}

std::size_t PairPhase::fused(const PairList& list, const Particles& p, const Box& box,
                             const ContactCoefficients& coef, bool setup, std::size_t lo,
                             std::size_t hi) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (list.size > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const LaneIO io = lane_io(list, p);
    const ContactCoefficients c = coef;
    const Vec3* x = p.position.data();
    const PairRecord* pair = io.pair;
    double* spring = io.spring;
    ContactResult* slot = io.slot;
    const ContactFlags flags{list.touching, spring, &scratch_[omp_get_thread_num()]->changed};
    const ThreadTimer timer(split_);
    const auto [first, last] =
        split_.range_within(omp_get_thread_num(), omp_get_num_threads(), lo, hi);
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

std::size_t PairPhase::batched(const PairList& list, const Particles& p, const Box& box,
                               const ContactCoefficients& coef, bool setup, std::size_t lo,
                               std::size_t hi) {
  std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (list.size > kParallelMin)
  {
    // each thread's own copies: kept in registers, never reloaded after a flag's store
    const PeriodicSeparation separation(box);
    const LaneIO io = lane_io(list, p);
    const ContactCoefficients c = coef;
    double* spring = io.spring;
    Scratch& scratch = *scratch_[omp_get_thread_num()];
    ContactBatch& b = scratch.batch;
    // positions as three doubles per particle (Vec3 is exactly that: core/kick_drift.hpp)
    const CandidateScan scan{reinterpret_cast<const double*>(p.position.data()), list.offsets,
                             list.reach_sq, separation,
                             ContactFlags{list.touching, spring, &scratch.changed}};
    const ThreadTimer timer(split_);
    const auto [first, last] =
        split_.range_within(omp_get_thread_num(), omp_get_num_threads(), lo, hi);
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

}  // namespace chute::core
