// Contiguous ranges of about equal cost for the threads of a team.
//
// Particles are kept sorted by cell with z slowest, so equal counts are unequal work: the
// lower half of the list holds the frozen base (nothing to integrate) and the densest
// contacts, the upper half the dilute free surface. Giving each thread a contiguous range
// keeps its data in its own cache (interleaved chunks of 256 pairs measured slower on two
// threads than on one); weighting the ranges by cost keeps the threads from waiting for
// each other at the end of the loop (barrier waits went from 12 % to 7 % of two-thread
// time at alpha 4). Which thread handles an item never
// changes the item's result (each writes only its own outputs), so the split is free for
// determinism.
//
// A cost model is only a model: at alpha = 1 the pair phase's first thread took 26 % longer
// than its second, at alpha = 8 the gather's second 18 % longer. So the split also learns:
// each thread records the time it spent on its range, and every kRounds loops the shares of
// the cost move halfway to those that would have taken every thread the same time. The
// learned shares outlive a new cost model (assign): what they correct, the machine and the
// parts of the pile each thread holds, changes slowly.
#pragma once

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <utility>
#include <vector>

namespace chute::core {

// Below this many items a loop runs on one thread: a parallel region costs more than it
// saves, and far more when the cores are shared with other work.
inline constexpr std::size_t kParallelMin = 2048;

class WorkSplit {
 public:
  static constexpr int kRounds = 8;  // loops timed before the shares move

  // costs[k] > 0: the relative cost of item k.
  void assign(const std::vector<double>& costs) {
    prefix_.assign(costs.size() + 1, 0.0);
    for (std::size_t k = 0; k < costs.size(); ++k) prefix_[k + 1] = prefix_[k] + costs[k];
  }

  std::size_t size() const { return prefix_.empty() ? 0 : prefix_.size() - 1; }

  // Items [first, last) of thread t in a team of nt: the boundaries split the total cost
  // in the learned shares (evenly until a team of nt has been timed); consecutive threads'
  // ranges meet, so together they cover every item once.
  std::pair<std::size_t, std::size_t> range(int t, int nt) const {
    return range_within(t, nt, 0, size());
  }
  // The same for a loop over items [lo, hi) only (the pairs with no ghost while the halo is
  // in flight, then the others): their cost split in the same shares. range() is
  // range_within(t, nt, 0, size()).
  std::pair<std::size_t, std::size_t> range_within(int t, int nt, std::size_t lo,
                                                   std::size_t hi) const {
    return {boundary(t, nt, lo, hi), boundary(t + 1, nt, lo, hi)};
  }

  // Before a team of nt threads starts on the ranges: sizes the timing (a new team size
  // starts again from even shares).
  void prepare(int nt) {
    if (static_cast<int>(seconds_.size()) == nt) return;
    seconds_.assign(static_cast<std::size_t>(nt), 0.0);
    fraction_.clear();
    rounds_ = 0;
  }
  // Thread t spent `seconds` on its range; each thread writes only its own entry.
  void record(int t, double seconds) {
    if (t >= 0 && static_cast<std::size_t>(t) < seconds_.size()) seconds_[t] += seconds;
  }
  // Whether the team being prepared has anything to learn (more than one thread); a lone
  // thread is not timed.
  bool timing() const { return seconds_.size() > 1; }
  // After the team's loop: every kRounds loops, moves the shares.
  void learn() {
    if (!timing() || ++rounds_ < kRounds) return;
    rounds_ = 0;
    const std::size_t nt = seconds_.size();
    std::vector<double> share(nt), rate(nt);
    double rates = 0.0;
    for (std::size_t t = 0; t < nt; ++t) {
      share[t] = fraction(t + 1, nt) - fraction(t, nt);
      // a thread that did nothing, or timed nothing, keeps its share
      rate[t] = seconds_[t] > 0.0 && share[t] > 0.0 ? share[t] / seconds_[t] : 0.0;
      rates += rate[t];
    }
    for (std::size_t t = 0; t < nt; ++t) seconds_[t] = 0.0;
    if (!(rates > 0.0)) return;
    std::vector<double> f(nt + 1, 0.0);
    for (std::size_t t = 0; t < nt; ++t) {
      // the share that would have taken thread t as long as the others
      const double balanced = rate[t] > 0.0 ? rate[t] / rates : share[t];
      // halfway there, and never below a tenth of an even share
      const double s = std::max(0.5 * (share[t] + balanced), 0.1 / static_cast<double>(nt));
      f[t + 1] = f[t] + s;
    }
    for (double& x : f) x /= f[nt];
    fraction_ = std::move(f);
  }

 private:
  // Thread t's range starts at this fraction of the total cost.
  double fraction(std::size_t t, std::size_t nt) const {
    if (fraction_.size() == nt + 1) return fraction_[t];
    return static_cast<double>(t) / static_cast<double>(nt);
  }

  std::size_t boundary(int t, int nt, std::size_t lo, std::size_t hi) const {
    if (t <= 0 || prefix_.empty()) return lo;
    if (t >= nt) return hi;
    const double target =
        prefix_[lo] + (prefix_[hi] - prefix_[lo]) *
                          fraction(static_cast<std::size_t>(t), static_cast<std::size_t>(nt));
    const auto at = std::lower_bound(prefix_.begin() + static_cast<std::ptrdiff_t>(lo),
                                     prefix_.begin() + static_cast<std::ptrdiff_t>(hi), target);
    return static_cast<std::size_t>(at - prefix_.begin());
  }

  std::vector<double> prefix_;
  std::vector<double> fraction_;  // nt + 1 learned boundaries, or empty
  std::vector<double> seconds_;   // per thread, since the shares last moved
  int rounds_ = 0;
};

// Within a parallel region: the calling thread's time from here to the end of its scope,
// recorded in the split whose range it worked on, if it is timing.
class ThreadTimer {
 public:
  explicit ThreadTimer(WorkSplit& split) : split_(split) {
    if (split_.timing()) start_ = std::chrono::steady_clock::now();
  }
  ~ThreadTimer() {
    if (!split_.timing()) return;
    split_.record(omp_get_thread_num(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ThreadTimer(const ThreadTimer&) = delete;
  ThreadTimer& operator=(const ThreadTimer&) = delete;

 private:
  WorkSplit& split_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace chute::core
