// The pair phase of a step: every candidate pair of the inner list tested, and where its
// spheres touch, its contact law evaluated into the pair's own slot, which the gather then
// sums in a fixed order (core/contact_gather.hpp). Two paths give the same bits (the tests
// compare them): `fused` tests each candidate and evaluates a touching one at once,
// scalar; `batched` lists a block's touching pairs and evaluates them a vector at a time in
// SIMD lanes (core/contact_batch.hpp). PairKernel::automatic times both after every list
// build and keeps the faster until the next.
//
// The phase owns what is its own: the tuner, each thread's scratch (the batched path's
// lanes, the pairs whose contact opened or closed) and the threads' split of the list. The
// list and the contact state on it are the engine's lists'; the phase reads and writes them
// through a PairList.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "core/contact_batch.hpp"
#include "core/contact_kernel.hpp"
#include "core/neighbor_list.hpp"
#include "core/simulation.hpp"
#include "core/state.hpp"
#include "core/work_split.hpp"

namespace chute::core {

// What the pair phase reads and writes of the inner list.
struct PairList {
  const PairRecord* pairs = nullptr;
  std::size_t size = 0;
  // pairs[0, interior) join two owned particles (all of them on one rank); over ranks the
  // pairs with a ghost follow, evaluated once the ghosts' new positions are in.
  std::size_t interior = 0;
  double* spring = nullptr;  // three per pair, as seen by pairs[k].i
  std::uint8_t* touching = nullptr;
  ContactResult* slot = nullptr;
  // The batched path's copy of what its distance test reads (core/candidate_scan.hpp): per
  // pair 3 i and 3 j, and (r_i + r_j)^2; null where the indices do not fit (fused only).
  const std::int32_t* offsets = nullptr;
  const double* reach_sq = nullptr;
};

// Over ranks, the ghost update in flight while the interior pairs are evaluated: they run in
// kChunks chunks with `progress` between them (the transport moves the messages on), then
// `finish` waits for the update and unpacks the ghosts, then the pairs with a ghost run.
// Which pairs go first changes no bit: each pair's result is its own.
struct HaloInFlight {
  static constexpr int kChunks = 4;
  std::function<void()> progress;
  std::function<void()> finish;
};

class PairPhase {
 public:
  struct Outcome {
    std::size_t touching = 0;  // pairs in contact
    bool batched = false;      // the path that ran
  };

  // One evaluation of the whole list at the particles' current positions and velocities
  // (`setup`: the springs are not advanced, LAMMPS's setup). Keeps the list's invariant: an
  // open pair's spring is zero.
  Outcome evaluate(const PairList& list, const Particles& p, const Box& box,
                   const ContactCoefficients& coef, PairKernel kernel, bool setup,
                   const HaloInFlight* halo = nullptr);

  // A new list: PairKernel::automatic times both paths again.
  void restart_tuning() { tuner_ = Tuner{}; }

  // Weighted at each list build by the pairs' costs, then learning from the threads' times.
  WorkSplit& split() { return split_; }

  // Calls fn(k) for every pair k whose contact opened or closed in the last evaluation.
  template <class Fn>
  void for_each_changed(Fn&& fn) const {
    for (const auto& s : scratch_)
      for (const std::uint32_t k : s->changed) fn(k);
  }

 private:
  // After a list build, the first evaluations alternate the two paths and are timed (the
  // very first, on caches the build has stirred, is not); then the path with the faster
  // best evaluation runs until the next build.
  struct Tuner {
    static constexpr int kTimedSteps = 16;
    int evaluations = 0;                 // since the build
    double seconds[2] = {1e300, 1e300};  // fastest evaluation: fused, batched
    bool batched = false;
  };
  // Per thread: the batched path's lanes and the pairs whose contact opened or closed.
  // Made once (zeroed, so lanes past a batch's last pair hold numbers).
  struct Scratch {
    ContactBatch batch;
    std::vector<std::uint32_t> changed;
  };

  // Pairs [lo, hi), each thread its share of them; the touching pairs' count.
  std::size_t fused(const PairList& list, const Particles& p, const Box& box,
                    const ContactCoefficients& coef, bool setup, std::size_t lo, std::size_t hi);
  std::size_t batched(const PairList& list, const Particles& p, const Box& box,
                      const ContactCoefficients& coef, bool setup, std::size_t lo,
                      std::size_t hi);

  Tuner tuner_;
  std::vector<std::unique_ptr<Scratch>> scratch_;
  WorkSplit split_;
};

}  // namespace chute::core
