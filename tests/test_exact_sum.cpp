// core/exact_sum.hpp: a sum whose bits do not depend on the order of its terms, carried
// over ranks as 32-bit limbs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/exact_sum.hpp"

using chute::core::ExactSum;

namespace {

ExactSum sum_of(const std::vector<double>& terms) {
  ExactSum s;
  for (double x : terms) s.add(x);
  return s;
}

// Terms like a profile's: slab volumes and momenta from 1e-12 to 1e4, of either sign.
std::vector<double> mixed_terms(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> exponent(-12.0, 4.0), sign(-1.0, 1.0);
  std::vector<double> out(n);
  for (double& x : out) x = std::copysign(std::pow(10.0, exponent(rng)), sign(rng));
  return out;
}

}  // namespace

TEST_CASE("an exact sum has the same bits in any order of its terms", "[exact_sum]") {
  std::vector<double> terms = mixed_terms(20000, 7);
  const ExactSum forward = sum_of(terms);
  std::reverse(terms.begin(), terms.end());
  CHECK(sum_of(terms) == forward);
  std::mt19937_64 rng(11);
  std::shuffle(terms.begin(), terms.end(), rng);
  CHECK(sum_of(terms) == forward);
  // ...and in parts added together (the ranks' partial sums)
  ExactSum a = sum_of({terms.begin(), terms.begin() + 7000});
  a += sum_of({terms.begin() + 7000, terms.end()});
  CHECK(a == forward);
  // while the plain double sum of the same terms does depend on the order
  double up = 0.0, down = 0.0;
  for (double x : terms) up += x;
  for (auto it = terms.rbegin(); it != terms.rend(); ++it) down += *it;
  CHECK(std::bit_cast<std::uint64_t>(up) != std::bit_cast<std::uint64_t>(down));
}

TEST_CASE("an exact sum keeps what a double sum loses to cancellation", "[exact_sum]") {
  ExactSum s;
  s.add(1.0e10);
  s.add(0.25);
  s.add(-1.0e10);
  CHECK(s.value() == 0.25);  // 1e10 + 0.25 - 1e10 in doubles is 0.25 too, but:
  ExactSum t;
  t.add(1.0e11);
  t.add(1.0e-5);
  t.add(-1.0e11);
  // in doubles 1e11 + 1e-5 - 1e11 is 1.52587890625e-05; the quantum (2^-64 = 5.4e-20)
  // keeps 1e-5 to within half of it
  const double plain = (1.0e11 + 1.0e-5) - 1.0e11;
  CHECK(std::fabs(plain - 1.0e-5) > 1e-6);
  CHECK(std::fabs(t.value() - 1.0e-5) < 3e-20);
  // a value of the quantum grid is kept exactly: 0.1 is not on it, 2^-60 is
  ExactSum q;
  for (int k = 0; k < 3; ++k) q.add(std::ldexp(1.0, -60));
  CHECK(q.value() == 3.0 * std::ldexp(1.0, -60));
}

TEST_CASE("an exact sum rounds each term to the nearest quantum", "[exact_sum]") {
  ExactSum below, above;
  below.add(std::ldexp(1.0, -66));  // a quarter quantum: rounds to 0
  above.add(std::ldexp(3.0, -66));  // three quarters: rounds to one quantum
  CHECK(below.value() == 0.0);
  CHECK(above.value() == std::ldexp(1.0, -64));
  ExactSum negative;
  negative.add(-2.5);
  negative.add(-std::ldexp(3.0, -66));
  CHECK(negative.value() == -2.5 - std::ldexp(1.0, -64));
}

TEST_CASE("the limbs of several partial sums add up to the limbs of their total",
          "[exact_sum]") {
  const std::vector<double> terms = mixed_terms(9000, 3);
  const ExactSum whole = sum_of(terms);
  // three "ranks", one of them with a negative partial sum
  std::vector<ExactSum> parts(3);
  for (std::size_t k = 0; k < terms.size(); ++k) parts[k % 3].add(terms[k]);
  parts[2].add(-5.0e6);
  ExactSum::Limbs sums{};
  for (const ExactSum& p : parts) {
    const ExactSum::Limbs l = p.limbs();
    for (int k = 0; k < 4; ++k) {
      CHECK(l[k] < (std::uint64_t{1} << 32));
      sums[k] += l[k];
    }
  }
  ExactSum expected = whole;
  expected.add(-5.0e6);
  CHECK(ExactSum::from_limb_sums(sums) == expected);
  // one rank: its own limbs carry back to itself
  CHECK(ExactSum::from_limb_sums(parts[2].limbs()) == parts[2]);
}

TEST_CASE("an exact sum refuses a NaN, a term beyond 2^40 and an overflowing total",
          "[exact_sum]") {
  ExactSum s;
  CHECK_THROWS_AS(s.add(std::numeric_limits<double>::quiet_NaN()), std::overflow_error);
  CHECK_THROWS_AS(s.add(std::numeric_limits<double>::infinity()), std::overflow_error);
  CHECK_THROWS_AS(s.add(std::ldexp(1.0, 40)), std::overflow_error);
  CHECK_NOTHROW(s.add(std::ldexp(1.0, 40) - 1.0));
  CHECK(s.value() == std::ldexp(1.0, 40) - 1.0);
  ExactSum big;
  // 2^23 terms just below 2^40 reach 2^63, the end of the range
  ExactSum chunk;
  for (int k = 0; k < 1 << 10; ++k) chunk.add(std::ldexp(1.0, 40) - 1.0);  // about 2^50
  CHECK_THROWS_AS(
      [&] {
        for (int k = 0; k < 1 << 14; ++k) big += chunk;  // about 2^64
      }(),
      std::overflow_error);
}
