// Thread ranges weighted by cost: every item in exactly one range, the costs balanced, and
// the shares moved to the threads' measured speeds.
#include <catch2/catch.hpp>

#include <utility>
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

TEST_CASE("ranges within part of the items split that part's cost in the same shares",
          "[core][work_split]") {
  // As the pair phase splits the pairs with no ghost, then the others.
  std::vector<double> costs(1000, 1.0);
  for (std::size_t k = 0; k < 500; ++k) costs[k] = 5.0;
  WorkSplit split;
  split.assign(costs);
  for (int nt : {1, 2, 3}) {
    for (int t = 0; t < nt; ++t) CHECK(split.range_within(t, nt, 0, 1000) == split.range(t, nt));
    std::vector<int> seen(costs.size(), 0);
    for (auto [lo, hi] : {std::pair<std::size_t, std::size_t>{0, 400}, {400, 1000}}) {
      std::size_t next = lo;
      for (int t = 0; t < nt; ++t) {
        const auto [first, last] = split.range_within(t, nt, lo, hi);
        CHECK(first == next);  // consecutive threads' ranges meet inside [lo, hi)
        CHECK(last <= hi);
        for (std::size_t k = first; k < last; ++k) ++seen[k];
        next = last;
      }
      CHECK(next == hi);
    }
    for (int count : seen) REQUIRE(count == 1);
  }
  // [400, 1000) costs 100 * 5 + 500 = 1000: two threads split it at 500
  CHECK(split.range_within(0, 2, 400, 1000) == std::pair<std::size_t, std::size_t>{400, 500});
  CHECK(split.range_within(1, 2, 400, 1000) == std::pair<std::size_t, std::size_t>{500, 1000});
}

TEST_CASE("an empty split gives empty ranges", "[core][work_split]") {
  WorkSplit split;
  split.assign({});
  CHECK(split.size() == 0);
  const auto [first, last] = split.range(1, 2);
  CHECK(first == 0);
  CHECK(last == 0);
}

TEST_CASE("the split learns the threads' measured speeds", "[core][work_split]") {
  // Equal costs, but thread 0 works at half the speed of thread 1: the shares that take both
  // the same time are 1/3 and 2/3.
  WorkSplit split;
  split.assign(std::vector<double>(3000, 1.0));
  split.prepare(2);
  CHECK(split.range(0, 2).second == 1500);
  for (int loop = 0; loop < 40 * WorkSplit::kRounds; ++loop) {
    const auto [a, b] = split.range(0, 2);
    const auto [c, d] = split.range(1, 2);
    REQUIRE(a == 0);
    REQUIRE(b == c);  // the ranges meet: every item once
    REQUIRE(d == 3000);
    split.record(0, 2.0 * static_cast<double>(b - a));
    split.record(1, 1.0 * static_cast<double>(d - c));
    split.learn();
    // nothing moves before kRounds loops have been timed
    if (loop < WorkSplit::kRounds - 1) REQUIRE(split.range(0, 2).second == 1500);
  }
  CHECK(split.range(0, 2).second == Approx(1000).margin(2));
  // a new cost model keeps the learned shares: twice the items, the same proportions
  split.assign(std::vector<double>(6000, 1.0));
  CHECK(split.range(0, 2).second == Approx(2000).margin(4));
  // another team size starts again from even shares
  split.prepare(3);
  CHECK(split.range(0, 3).second == 2000);
  CHECK(split.range(1, 3).second == 4000);
}

TEST_CASE("a thread that timed nothing keeps its share", "[core][work_split]") {
  WorkSplit split;
  split.assign(std::vector<double>(100, 1.0));
  split.prepare(2);
  for (int loop = 0; loop < WorkSplit::kRounds; ++loop) split.learn();
  CHECK(split.range(0, 2).second == 50);
}
