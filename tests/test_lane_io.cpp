// The batched pair path's lane copies (core/lane_io.hpp): every build (the baseline
// target's and, where this CPU has them, AVX2's and AVX-512's fill, which drains with
// AVX2's) fills the lanes from the listed pairs and drains them back to springs and slots
// with the scalar copies' bits, for every count of listed pairs from 1 to a batch's
// capacity (so the wide builds' groups of four and their tails both run), listed in a
// random order.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "core/lane_io.hpp"
#include "support/simd_builds.hpp"

using chute::core::ContactBatch;
using chute::core::ContactResult;
using chute::core::LaneIO;
using chute::core::PairRecord;
using chute::core::Vec3;
using chute::test::same_bits;

namespace {

using FillFunction = void (*)(const LaneIO&, const std::uint32_t*, std::size_t, ContactBatch&);
using DrainFunction = void (*)(const LaneIO&, const std::uint32_t*, std::size_t,
                               const ContactBatch&);

struct Pile {
  std::vector<Vec3> v, w;
  std::vector<double> r;
  std::vector<PairRecord> pairs;
  std::vector<double> spring;
  std::vector<ContactResult> slots;

  explicit Pile(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::size_t particles = 300, n_pairs = 2 * ContactBatch::kCapacity;
    for (std::size_t k = 0; k < particles; ++k) {
      v.emplace_back(u(rng), u(rng), u(rng));
      w.emplace_back(u(rng), u(rng), u(rng));
      r.push_back(0.5 + 0.5 * std::abs(u(rng)));
    }
    std::uniform_int_distribution<std::uint32_t> pick(0, particles - 1);
    for (std::size_t k = 0; k < n_pairs; ++k) {
      std::uint32_t i = pick(rng), j = pick(rng);
      while (j == i) j = pick(rng);
      pairs.push_back({i, j, r[i] + r[j], 10.0 * std::abs(u(rng))});
      for (int c = 0; c < 3; ++c) spring.push_back(u(rng) * 1e-3);
    }
    slots.resize(n_pairs);
  }
  LaneIO io() { return {pairs.data(), v.data(), w.data(), r.data(), spring.data(), slots.data()}; }
};

// Every lane array a fill or the contact law writes, so a drain has something to copy.
void scribble(ContactBatch& b, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double* a : {b.f0, b.f1, b.f2, b.t0, b.t1, b.t2, b.half_overlap, b.h0, b.h1, b.h2})
    for (std::size_t l = 0; l < ContactBatch::kCapacity; ++l) a[l] = u(rng);
}

}  // namespace

TEST_CASE("lane copies: every build fills and drains with the scalar copies' bits", "[core]") {
  if (!chute::core::batch_has_avx2()) WARN("this CPU (or build) has no AVX2: the baseline build only");
  const auto fills = chute::test::simd_builds<FillFunction>(chute::core::generic::fill_lanes,
                                                             chute::core::avx2::fill_lanes,
                                                             chute::core::avx512::fill_lanes);
  const auto drains = chute::test::simd_builds<DrainFunction>(chute::core::generic::drain_lanes,
                                                               chute::core::avx2::drain_lanes,
                                                               chute::core::avx2::drain_lanes);
  std::mt19937_64 rng(11);
  for (std::size_t n = 1; n <= ContactBatch::kCapacity; ++n) {
    INFO(n << " listed");
    std::vector<std::uint32_t> listed(2 * ContactBatch::kCapacity);
    std::iota(listed.begin(), listed.end(), 0u);
    std::shuffle(listed.begin(), listed.end(), rng);
    listed.resize(n);
    for (std::size_t build = 0; build < fills.size(); ++build) {
      INFO("build " << fills[build].first);
      const FillFunction fill = fills[build].second;
      const DrainFunction drain = drains[build].second;
      Pile expected(5), got(5);
      auto want = std::make_unique<ContactBatch>(), have = std::make_unique<ContactBatch>();
      for (std::size_t m = 0; m < n; ++m) chute::core::fill_lane(expected.io(), listed.data(), m, *want);
      fill(got.io(), listed.data(), n, *have);
      for (std::size_t m = 0; m < n; ++m) {
        INFO("lane " << m);
        bool same = true;
        for (const auto member : {&ContactBatch::radsum, &ContactBatch::eta_n, &ContactBatch::vr0,
                                  &ContactBatch::vr1, &ContactBatch::vr2, &ContactBatch::wr0,
                                  &ContactBatch::wr1, &ContactBatch::wr2, &ContactBatch::h0,
                                  &ContactBatch::h1, &ContactBatch::h2})
          same = same && same_bits(((*have).*member)[m], ((*want).*member)[m]);
        REQUIRE(same);
      }
      scribble(*want, n);
      scribble(*have, n);
      for (std::size_t m = 0; m < n; ++m) chute::core::drain_lane(expected.io(), listed.data(), m, *want);
      drain(got.io(), listed.data(), n, *have);
      for (std::size_t k = 0; k < got.pairs.size(); ++k) {
        INFO("pair " << k);
        bool same = same_bits(got.slots[k].half_overlap, expected.slots[k].half_overlap);
        for (int c = 0; c < 3; ++c)
          same = same && same_bits(got.spring[3 * k + c], expected.spring[3 * k + c]) &&
                 same_bits(got.slots[k].f[c], expected.slots[k].f[c]) &&
                 same_bits(got.slots[k].tor[c], expected.slots[k].tor[c]);
        REQUIRE(same);
      }
    }
  }
}
