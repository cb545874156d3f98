// core/pair_phase.hpp as a unit, on a hand-made list: both paths give the same springs,
// flags and slots to the bit; an open pair's spring is zero; the pairs whose contact opened
// or closed are reported; a halo in flight runs the interior pairs in chunks with progress
// between them, then the rest, to the same bits; the automatic choice alternates while it
// times the paths and keeps one afterwards, until told the list is new.
#include <catch2/catch.hpp>

#include <bit>
#include <cstdint>
#include <set>
#include <vector>

#include "core/pair_phase.hpp"
#include "core/rng.hpp"

using namespace chute::core;

namespace {

// A row of 40 spheres along x, every neighbour pair listed, half of them overlapping; the
// spheres' velocities and spins are random, so the tangential springs grow.
struct Row {
  Box box{60.0, 10.0};
  Particles p;
  std::vector<PairRecord> pairs;
  std::vector<double> spring;
  std::vector<std::uint8_t> touching;
  std::vector<ContactResult> slot;
  std::vector<std::int32_t> offsets;
  std::vector<double> reach_sq;
  ContactCoefficients coef{2e5, 2e5 * 2.0 / 7.0, 0.5, 0.05, 0.0, 5e-5};

  Row() {
    for (std::uint64_t k = 0; k < 40; ++k) {
      const double gap = k % 2 == 0 ? 0.98 : 1.02;  // pairs (odd, even) overlap, others not
      const double x = k == 0 ? 1.0 : p.position.back().x() + gap;
      p.add(k, Species::fine, false, 0.5, 1.0, {x, 5.0, 1.0});
      for (int c = 0; c < 3; ++c) {
        p.velocity[k][c] = uniform(-0.3, 0.3, 9, k, Purpose::test, c);
        p.angular_velocity[k][c] = uniform(-1, 1, 9, k, Purpose::test, 3 + c);
      }
    }
    for (std::uint32_t k = 0; k + 1 < 40; ++k) {
      pairs.push_back({k, k + 1, 1.0, 0.05 * std::sqrt(2e5 * 0.5)});
      offsets.push_back(static_cast<std::int32_t>(3 * k));
      offsets.push_back(static_cast<std::int32_t>(3 * (k + 1)));
      reach_sq.push_back(1.0);
    }
    spring.assign(3 * pairs.size(), 0.0);
    touching.assign(pairs.size(), 0);
    slot.resize(pairs.size());
  }
  PairList list(bool batched_available = true) {
    return {pairs.data(), pairs.size(), pairs.size() / 2, spring.data(), touching.data(),
            slot.data(), batched_available ? offsets.data() : nullptr, reach_sq.data()};
  }
  // A few steps of drift, so contacts open and close.
  void drift(double dt) {
    for (std::size_t k = 0; k < p.size(); ++k) p.position[k] += dt * p.velocity[k];
  }
};

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

std::vector<double> slot_values(const Row& r) {
  std::vector<double> out;
  for (std::size_t k = 0; k < r.slot.size(); ++k) {
    if (!r.touching[k]) continue;  // an open pair's slot is not read
    for (double x : r.slot[k].f) out.push_back(x);
    for (double x : r.slot[k].tor) out.push_back(x);
  }
  return out;
}

// Ten evaluations with a drift between them, by `kernel`, optionally with a halo in flight.
Row evaluated(PairKernel kernel, bool halo, int* progress_calls = nullptr,
              int* finish_calls = nullptr) {
  Row r;
  PairPhase phase;
  phase.split().assign(std::vector<double>(r.pairs.size(), 1.0));
  for (int s = 0; s < 10; ++s) {
    HaloInFlight h;
    h.progress = [&] {
      if (progress_calls) ++*progress_calls;
    };
    h.finish = [&] {
      if (finish_calls) ++*finish_calls;
    };
    phase.evaluate(r.list(), r.p, r.box, r.coef, kernel, s == 0, halo ? &h : nullptr);
    r.drift(0.02);
  }
  return r;
}

}  // namespace

TEST_CASE("the pair phase's two paths give the same bits, open pairs unsprung",
          "[core][pair_phase]") {
  const Row fused = evaluated(PairKernel::fused, false);
  const Row batched = evaluated(PairKernel::batched, false);
  CHECK(fused.touching == batched.touching);
  CHECK(same_bits(fused.spring, batched.spring));
  CHECK(same_bits(slot_values(fused), slot_values(batched)));
  std::size_t touching = 0;
  for (std::size_t k = 0; k < fused.pairs.size(); ++k) {
    touching += fused.touching[k];
    if (fused.touching[k]) continue;
    for (int c = 0; c < 3; ++c) CHECK(fused.spring[3 * k + c] == 0.0);
  }
  CHECK(touching > 5);
  CHECK(touching < fused.pairs.size());
}

TEST_CASE("with a halo in flight the interior pairs run in chunks first, to the same bits",
          "[core][pair_phase]") {
  int progress = 0, finish = 0;
  const Row plain = evaluated(PairKernel::fused, false);
  const Row halo = evaluated(PairKernel::fused, true, &progress, &finish);
  CHECK(progress == 10 * HaloInFlight::kChunks);
  CHECK(finish == 10);
  CHECK(plain.touching == halo.touching);
  CHECK(same_bits(plain.spring, halo.spring));
  CHECK(same_bits(slot_values(plain), slot_values(halo)));
}

TEST_CASE("the pair phase reports the pairs whose contact opened or closed",
          "[core][pair_phase]") {
  Row r;
  PairPhase phase;
  phase.split().assign(std::vector<double>(r.pairs.size(), 1.0));
  const PairPhase::Outcome first =
      phase.evaluate(r.list(), r.p, r.box, r.coef, PairKernel::fused, true);
  std::set<std::uint32_t> changed;
  phase.for_each_changed([&](std::uint32_t k) { changed.insert(k); });
  // from no contact, every touching pair closed
  CHECK(changed.size() == first.touching);
  // pair k joins spheres k and k + 1; pair 1 overlaps (0.98 apart), pair 2 does not (1.02)
  REQUIRE(r.touching[1] == 1);
  REQUIRE(r.touching[2] == 0);
  r.p.position[2].z() += 0.5;  // lifts sphere 2: pair 1 opens, pair 2 stays open
  phase.evaluate(r.list(), r.p, r.box, r.coef, PairKernel::fused, false);
  changed.clear();
  phase.for_each_changed([&](std::uint32_t k) { changed.insert(k); });
  CHECK(changed == std::set<std::uint32_t>{1});
  CHECK(r.touching[1] == 0);
}

TEST_CASE("automatic: both paths while timing, then one until the list is new",
          "[core][pair_phase]") {
  Row r;
  PairPhase phase;
  phase.split().assign(std::vector<double>(r.pairs.size(), 1.0));
  std::set<bool> timing, after;
  for (int s = 0; s < 17; ++s)
    timing.insert(phase.evaluate(r.list(), r.p, r.box, r.coef, PairKernel::automatic, false).batched);
  for (int s = 0; s < 10; ++s)
    after.insert(phase.evaluate(r.list(), r.p, r.box, r.coef, PairKernel::automatic, false).batched);
  CHECK(timing == std::set<bool>{false, true});
  CHECK(after.size() == 1);
  phase.restart_tuning();
  CHECK(phase.evaluate(r.list(), r.p, r.box, r.coef, PairKernel::automatic, false).batched);
  // without the batched path's copies only the fused path can run
  CHECK_FALSE(phase.evaluate(r.list(false), r.p, r.box, r.coef, PairKernel::batched, false).batched);
}
