// The contact law in SIMD lanes (core/contact_batch.hpp) against the scalar kernel
// (core/contact_kernel.hpp), bit for bit, lane by lane: every build (the baseline target's
// and, where this CPU has them, AVX2 and AVX-512), with and without a tangential spring and dashpot, in
// the setup evaluation and in a step, over inputs that take every branch of the law.
#include <catch2/catch.hpp>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "core/contact_batch.hpp"

using chute::core::ContactBatch;
using chute::core::ContactCoefficients;
using chute::core::ContactResult;

namespace {

using BatchFunction = void (*)(const ContactCoefficients&, ContactBatch&, std::size_t, bool);

// How often each branch of the scalar law was taken, to show the inputs reach them all.
struct Branches {
  int reprojected = 0, capped_spring = 0, capped_no_spring = 0;
};

// Random contacts: overlaps from 1e-7 to 1e-2 of the radius sum, relative motion and
// springs over five decades (so that the Coulomb cap is and is not reached), springs with
// and without a normal part (so that the re-projection is and is not needed), and zero
// springs.
void fill(ContactBatch& b, std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), u01(0.0, 1.0);
  std::uniform_int_distribution<int> decade(-3, 2);
  for (std::size_t l = 0; l < n; ++l) {
    double d[3] = {unit(rng), unit(rng), unit(rng)};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double radsum = 0.9 + u01(rng);
    const double r = radsum * (1.0 - std::pow(10.0, -7.0 + 5.0 * u01(rng)));
    for (double& c : d) c *= r / len;
    b.d0[l] = d[0], b.d1[l] = d[1], b.d2[l] = d[2];
    b.rsq[l] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    b.radsum[l] = radsum;
    b.eta_n[l] = 10.0 * u01(rng);
    const double sv = std::pow(10.0, decade(rng)), sh = std::pow(10.0, decade(rng) - 2);
    b.vr0[l] = sv * unit(rng), b.vr1[l] = sv * unit(rng), b.vr2[l] = sv * unit(rng);
    b.wr0[l] = sv * unit(rng), b.wr1[l] = sv * unit(rng), b.wr2[l] = sv * unit(rng);
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0) {
      b.h0[l] = b.h1[l] = b.h2[l] = 0.0;
    } else {
      b.h0[l] = sh * unit(rng), b.h1[l] = sh * unit(rng), b.h2[l] = sh * unit(rng);
      if (kind == 1) {  // in the tangent plane: no re-projection needed
        const double nx = d[0] / r, ny = d[1] / r, nz = d[2] / r;
        const double along = b.h0[l] * nx + b.h1[l] * ny + b.h2[l] * nz;
        b.h0[l] -= along * nx, b.h1[l] -= along * ny, b.h2[l] -= along * nz;
      }
    }
  }
}

// Evaluates the batch's lanes with `f` and each lane with the scalar kernel; every output
// must have the same bits.
void compare(BatchFunction f, const ContactCoefficients& c, bool setup, unsigned seed,
             Branches& seen) {
  constexpr std::size_t lanes = ContactBatch::kCapacity;
  auto batch = std::make_unique<ContactBatch>();
  ContactBatch& b = *batch;
  std::mt19937_64 rng(seed);
  fill(b, lanes, rng);
  ContactBatch before = b;
  f(c, b, lanes, setup);
  for (std::size_t l = 0; l < lanes; ++l) {
    const double d[3] = {before.d0[l], before.d1[l], before.d2[l]};
    const double vr[3] = {before.vr0[l], before.vr1[l], before.vr2[l]};
    const double wr[3] = {before.wr0[l], before.wr1[l], before.wr2[l]};
    double h[3] = {before.h0[l], before.h1[l], before.h2[l]};
    ContactResult out{};
    chute::core::evaluate_contact(c, d, before.rsq[l], before.radsum[l], vr, wr,
                                  before.eta_n[l], h, setup, out);
    auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    INFO("lane " << l << ", seed " << seed);
    CHECK(bits(b.f0[l]) == bits(out.f[0]));
    CHECK(bits(b.f1[l]) == bits(out.f[1]));
    CHECK(bits(b.f2[l]) == bits(out.f[2]));
    CHECK(bits(b.t0[l]) == bits(out.tor[0]));
    CHECK(bits(b.t1[l]) == bits(out.tor[1]));
    CHECK(bits(b.t2[l]) == bits(out.tor[2]));
    CHECK(bits(b.half_overlap[l]) == bits(out.half_overlap));
    CHECK(bits(b.h0[l]) == bits(h[0]));
    CHECK(bits(b.h1[l]) == bits(h[1]));
    CHECK(bits(b.h2[l]) == bits(h[2]));
    // which branches the scalar law took, from its inputs and results
    const double r = std::sqrt(before.rsq[l]);
    const double normal[3] = {d[0] / r, d[1] / r, d[2] / r};
    const double vnnr = vr[0] * normal[0] + vr[1] * normal[1] + vr[2] * normal[2];
    const double fs_crit = c.friction * std::fabs(c.k_n * (before.radsum[l] - r) -
                                                  before.eta_n[l] * vnnr);
    const double rsht =
        before.h0[l] * normal[0] + before.h1[l] * normal[1] + before.h2[l] * normal[2];
    if (!setup && std::fabs(rsht) * c.k_t > chute::core::kFrameUpdateEpsilon * fs_crit)
      ++seen.reprojected;
    // in the setup evaluation only the cap changes a spring
    if (setup && (h[0] != before.h0[l] || h[1] != before.h1[l] || h[2] != before.h2[l]))
      ++seen.capped_spring;
    // a zero spring capped: no tangential force at all, though the dashpot pulls
    const bool zero_spring = before.h0[l] == 0.0 && before.h1[l] == 0.0 && before.h2[l] == 0.0;
    if (setup && zero_spring && c.k_t > 0.0 && c.tangential_damping > 0.0 && out.tor[0] == 0.0 &&
        out.tor[1] == 0.0 && out.tor[2] == 0.0)
      ++seen.capped_no_spring;
  }
}

std::vector<std::pair<const char*, BatchFunction>> builds() {
  std::vector<std::pair<const char*, BatchFunction>> b{{"baseline", chute::core::generic::evaluate}};
  if (chute::core::batch_has_avx2()) b.emplace_back("avx2", chute::core::avx2::evaluate);
  if (chute::core::batch_has_avx512()) b.emplace_back("avx512", chute::core::avx512::evaluate);
  return b;
}

}  // namespace

TEST_CASE("contact batch: every lane has the scalar kernel's bits, in every build",
          "[core][contact][batch]") {
  // k_n, k_t, mu, beta (unused by the kernel), eta_t / eta_n, dt
  const ContactCoefficients with_spring{2.0e5, 2.0e5 * 2.0 / 7.0, 0.5, 0.0, 0.0, 5e-5};
  const ContactCoefficients with_dashpot{2.0e5, 2.0e5 * 2.0 / 7.0, 0.5, 0.0, 0.5, 5e-5};
  const ContactCoefficients no_spring{2.0e5, 0.0, 0.5, 0.0, 0.5, 5e-5};
  if (!chute::core::batch_has_avx2()) WARN("this CPU (or build) has no AVX2: the baseline build only");
  if (!chute::core::batch_has_avx512()) WARN("this CPU (or build) has no AVX-512: not tested");
  for (const auto& [name, f] : builds()) {
    INFO("build " << name);
    Branches seen;
    unsigned seed = 0;
    for (const auto& c : {with_spring, with_dashpot, no_spring})
      for (bool setup : {false, true})
        for (int rep = 0; rep < 8; ++rep) compare(f, c, setup, ++seed, seen);
    CHECK(seen.reprojected > 100);
    CHECK(seen.capped_spring > 100);
    CHECK(seen.capped_no_spring > 10);
  }
}
