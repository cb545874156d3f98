// The batched path's distance test (core/candidate_scan.hpp): every build (the baseline
// target's and, where this CPU has them, AVX2 and AVX-512) against PeriodicSeparation and
// the fused path's touching rule, bit for bit: the listed candidates and their separations,
// the flags, the changed list and the zeroed springs, for blocks of every length from 1 to
// the batch's capacity (so the wide builds' groups of four or eight and their tails run).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "core/candidate_scan.hpp"
#include "support/simd_builds.hpp"

using chute::core::Box;
using chute::core::CandidateScan;
using chute::core::ContactBatch;
using chute::core::ContactFlags;
using chute::core::PeriodicSeparation;
using chute::core::Vec3;
using chute::test::same_bits;

namespace {

using ScanFunction = std::size_t (*)(const CandidateScan&, std::size_t, std::size_t,
                                     ContactBatch&, std::uint32_t*);

// A pile's worth of candidates: particles anywhere in the box (a tenth within 0.3 of a
// periodic face, so the minimum image wraps both ways), one at NaN; reaches drawn around
// each pair's distance, so that about half touch; flags set at random, so that contacts
// both open and close; nonzero springs where a flag is set.
struct Candidates {
  Box box{7.3, 5.1};
  std::vector<Vec3> x;
  std::vector<std::int32_t> offsets;
  std::vector<double> reach_sq;
  std::vector<std::uint8_t> touching;
  std::vector<double> spring;

  explicit Candidates(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const std::size_t particles = 400, pairs = 3000;
    for (std::size_t k = 0; k < particles; ++k) {
      double px = box.lx * u01(rng), py = box.ly * u01(rng);
      if (k % 10 == 0) px = u01(rng) < 0.5 ? 0.3 * u01(rng) : box.lx - 0.3 * u01(rng);
      if (k % 10 == 5) py = u01(rng) < 0.5 ? 0.3 * u01(rng) : box.ly - 0.3 * u01(rng);
      x.emplace_back(px, py, 3.0 * u01(rng));
    }
    x[17] = Vec3(std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0);
    const PeriodicSeparation separation(box);
    std::uniform_int_distribution<std::int32_t> pick(0, static_cast<std::int32_t>(particles) - 1);
    for (std::size_t k = 0; k < pairs; ++k) {
      std::int32_t i = pick(rng), j = pick(rng);
      while (j == i) j = pick(rng);
      offsets.push_back(3 * i);
      offsets.push_back(3 * j);
      double d[3];
      const double r = std::sqrt(separation(x[i], x[j], d));
      const double reach = (std::isnan(r) ? 1.0 : r) * (0.8 + 0.4 * u01(rng));
      reach_sq.push_back(reach * reach);
      touching.push_back(u01(rng) < 0.5);
      for (int c = 0; c < 3; ++c) spring.push_back(touching.back() ? u01(rng) - 0.5 : 0.0);
    }
  }

  CandidateScan scan(std::vector<std::uint32_t>& changed) {
    return {reinterpret_cast<const double*>(x.data()), offsets.data(), reach_sq.data(),
            PeriodicSeparation(box), ContactFlags{touching.data(), spring.data(), &changed}};
  }
};

}  // namespace

TEST_CASE("candidate scan: every build lists the touching candidates with PeriodicSeparation's bits",
          "[core]") {
  if (!chute::core::batch_has_avx2()) WARN("this CPU (or build) has no AVX2: the baseline build only");
  const Candidates start(7);
  const PeriodicSeparation separation(start.box);
  std::size_t listed_total = 0, opened = 0, closed = 0, wrapped = 0, nan_listed = 0;
  for (const auto& [name, scan_function] : chute::test::simd_builds<ScanFunction>(
           chute::core::generic::scan_candidates, chute::core::avx2::scan_candidates,
           chute::core::avx512::scan_candidates)) {
    INFO("build " << name);
    Candidates c = start;
    std::vector<std::uint32_t> changed;
    const CandidateScan scan = c.scan(changed);
    auto b = std::make_unique<ContactBatch>();
    std::uint32_t listed[ContactBatch::kCapacity];
    // blocks of every length 1..kCapacity, one after another over the candidates
    std::size_t first = 0, length = 1;
    while (first < start.reach_sq.size()) {
      const std::size_t last = std::min(start.reach_sq.size(), first + length);
      changed.clear();
      const std::size_t n = scan_function(scan, first, last, *b, listed);
      std::size_t m = 0;
      std::vector<std::uint32_t> expect_changed;
      for (std::size_t k = first; k < last; ++k) {
        const Vec3& xi = start.x[start.offsets[2 * k] / 3];
        const Vec3& xj = start.x[start.offsets[2 * k + 1] / 3];
        double d[3];
        const double rsq = separation(xi, xj, d);
        const bool touches = !(rsq >= start.reach_sq[k]);
        REQUIRE(c.touching[k] == touches);
        if (touches != static_cast<bool>(start.touching[k])) {
          expect_changed.push_back(static_cast<std::uint32_t>(k));
          (touches ? closed : opened) += 1;
        }
        for (int q = 0; q < 3; ++q) {
          const double h = start.touching[k] && !touches ? 0.0 : start.spring[3 * k + q];
          REQUIRE(same_bits(c.spring[3 * k + q], h));
        }
        if (!touches) continue;
        REQUIRE(m < n);
        REQUIRE(listed[m] == k);
        REQUIRE(same_bits(b->d0[m], d[0]));
        REQUIRE(same_bits(b->d1[m], d[1]));
        REQUIRE(same_bits(b->d2[m], d[2]));
        REQUIRE(same_bits(b->rsq[m], rsq));
        wrapped += std::fabs(xi.x() - xj.x()) > 0.5 * start.box.lx ||
                   std::fabs(xi.y() - xj.y()) > 0.5 * start.box.ly;
        nan_listed += std::isnan(rsq);
        ++m;
      }
      REQUIRE(m == n);
      REQUIRE(changed == expect_changed);
      listed_total += n;
      first = last;
      length = length % ContactBatch::kCapacity + 1;
    }
  }
  // the inputs reach what they are meant to: listings, both changes, wraps and a NaN
  CHECK(listed_total > 1000);
  CHECK(opened > 100);
  CHECK(closed > 100);
  CHECK(wrapped > 10);
  CHECK(nan_listed > 0);
}
