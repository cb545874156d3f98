// Thread ranges weighted by cost: every item in exactly one range, the costs balanced.
#include <catch2/catch.hpp>

#include <vector>

#include "core/work_split.hpp"

using chute::core::WorkSplit;

TEST_CASE("thread ranges cover every item once and balance the cost", "[core][work_split]") {
  // The first half costs 5 per item, the second 1: equal counts would be unequal work.
  std::vector<double> costs(1000, 1.0);
  for (std::size_t k = 0; k < 500; ++k) costs[k] = 5.0;
  WorkSplit split;
  split.assign(costs);
  REQUIRE(split.size() == 1000);
  for (int nt : {1, 2, 3, 7}) {
    std::vector<int> seen(costs.size(), 0);
    double largest = 0.0;
    for (int t = 0; t < nt; ++t) {
      const auto [first, last] = split.range(t, nt);
      REQUIRE(first <= last);
      double cost = 0.0;
      for (std::size_t k = first; k < last; ++k) {
        ++seen[k];
        cost += costs[k];
      }
      largest = std::max(largest, cost);
    }
    for (int count : seen) REQUIRE(count == 1);
    // No thread gets more than its share plus one item.
    CHECK(largest <= 3000.0 / nt + 5.0);
  }
  const auto [first, last] = split.range(0, 2);
  CHECK(first == 0);
  CHECK(last == 300);  // 300 items at 5 = half of the total 3000
}

TEST_CASE("an empty split gives empty ranges", "[core][work_split]") {
  WorkSplit split;
  split.assign({});
  CHECK(split.size() == 0);
  const auto [first, last] = split.range(1, 2);
  CHECK(first == 0);
  CHECK(last == 0);
}
