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
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace chute::core {

class WorkSplit {
 public:
  // costs[k] > 0: the relative cost of item k.
  void assign(const std::vector<double>& costs) {
    prefix_.assign(costs.size() + 1, 0.0);
    for (std::size_t k = 0; k < costs.size(); ++k) prefix_[k + 1] = prefix_[k] + costs[k];
  }

  std::size_t size() const { return prefix_.empty() ? 0 : prefix_.size() - 1; }

  // Items [first, last) of thread t in a team of nt: the boundaries split the total cost
  // evenly; consecutive threads' ranges meet, so together they cover every item once.
  std::pair<std::size_t, std::size_t> range(int t, int nt) const {
    return {boundary(t, nt), boundary(t + 1, nt)};
  }

 private:
  std::size_t boundary(int t, int nt) const {
    if (t <= 0) return 0;
    if (t >= nt) return size();
    const double target = prefix_.back() * static_cast<double>(t) / static_cast<double>(nt);
    return static_cast<std::size_t>(std::lower_bound(prefix_.begin(), prefix_.end(), target) -
                                    prefix_.begin());
  }

  std::vector<double> prefix_;
};

}  // namespace chute::core
