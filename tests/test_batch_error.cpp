// The batch-means standard error (experiments/batch_error.hpp) against hand-computed cases.
#include "experiments/batch_error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

using chute::experiments::batch_standard_error;

TEST_CASE("batch error: the scatter of consecutive batches' means over sqrt(batches)",
          "[batch_error]") {
  // y = t at t = 1..10 over (0, 10] in 5 batches of two samples: means 1.5, 3.5, ..., 9.5,
  // whose deviations from 5.5 are -4, -2, 0, 2, 4: sd (n - 1) = sqrt(40 / 4), over sqrt(5).
  std::vector<double> t, y;
  for (int k = 1; k <= 10; ++k) t.push_back(k), y.push_back(k);
  REQUIRE(batch_standard_error(t, y, 0.0, 10.0, 5) == Approx(std::sqrt(10.0) / std::sqrt(5.0)));
  // A constant series has no error at all.
  REQUIRE(batch_standard_error(t, std::vector<double>(10, 0.3), 0.0, 10.0, 5) == 0.0);
}

TEST_CASE("batch error: samples correlated within a batch do not shrink the error",
          "[batch_error]") {
  // Each batch holds 100 copies of one value: the samples' own scatter over sqrt(500) would
  // claim 0.04; the batches' is that of 5 values.
  std::vector<double> t, y;
  const double level[5] = {1.0, -1.0, 1.0, -1.0, 0.0};
  for (int k = 1; k <= 500; ++k) {
    t.push_back(k / 10.0);
    y.push_back(level[(k - 1) / 100]);
  }
  // means 1 -1 1 -1 0: mean 0, squares 4, sd 1, error 1 / sqrt(5)
  REQUIRE(batch_standard_error(t, y, 0.0, 50.0, 5) == Approx(1.0 / std::sqrt(5.0)));
}

// (No brackets in a test's name: Catch reads them as tags when CTest runs it by name.)
TEST_CASE(
    "batch error: the window excludes its start and holds its end, non-finite samples "
    "are skipped, and the first batches take the remainder",
    "[batch_error]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // t = 0 is outside (0, 5]; the NaN is skipped: samples 1, 3, 4, 6 in 2 batches: means 2, 5
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  const std::vector<double> y = {100.0, 1.0, nan, 3.0, 4.0, 6.0};
  REQUIRE(batch_standard_error(t, y, 0.0, 5.0, 2) == Approx(std::sqrt(4.5) / std::sqrt(2.0)));
  // 5 samples 1, 2, 3, 4, 10 in 2 batches: 3 then 2, means 2 and 7
  const std::vector<double> t5 = {1, 2, 3, 4, 5}, y5 = {1, 2, 3, 4, 10};
  REQUIRE(batch_standard_error(t5, y5, 0.0, 5.0, 2) == Approx(std::sqrt(12.5) / std::sqrt(2.0)));
}

TEST_CASE("batch error: too little to say gives NaN, not a smaller claim", "[batch_error]") {
  const std::vector<double> t = {1.0, 2.0, 3.0}, y = {1.0, 2.0, 3.0};
  REQUIRE(std::isnan(batch_standard_error(t, y, 0.0, 3.0, 5)));           // fewer samples
  REQUIRE(std::isnan(batch_standard_error(t, y, 0.0, 3.0, 1)));           // one batch
  REQUIRE(std::isnan(batch_standard_error(t, y, 3.0, 3.0, 3)));           // empty window
  REQUIRE(std::isnan(batch_standard_error(t, {1.0, 2.0}, 0.0, 3.0, 3)));  // lengths differ
  REQUIRE(batch_standard_error(t, y, 0.0, 3.0, 3) == Approx(1.0 / std::sqrt(3.0)));
}
