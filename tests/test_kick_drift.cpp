// The half-steps of core/kick_drift.hpp: both builds (the baseline target's and, where this
// CPU has it, AVX2) against KickDrift::one particle by particle, bit for bit: positions,
// velocities, spins, images and the rebuild flag, with and without the pending closing
// kick, over ranges of every length from 1 to 13 (so the AVX2 build's groups of four and
// its tail both run), with frozen particles, crossings of every periodic face, a NaN, and
// particles on both sides of half the skin; and the closing kick alone.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "core/contact_batch.hpp"
#include "core/kick_drift.hpp"
#include "support/simd_builds.hpp"

using chute::core::Box;
using chute::core::KickDrift;
using chute::core::ParticleArrays;
using chute::core::Particles;
using chute::core::SkinCheck;
using chute::core::Vec3;
using chute::test::same_bits;

namespace {

using KickDriftFunction = bool (*)(const KickDrift&, std::size_t, std::size_t);
using ClosingKickFunction = void (*)(const ParticleArrays&, std::size_t, std::size_t);

// Particles near the faces of the box (a quarter within a step's drift of one), a few frozen,
// one at NaN; positions at the last build, for a few of them, around half the skin.
struct Pile {
  Box box{6.1, 4.3};
  double dt = 0.01, skin = 0.15;
  Particles p;
  std::vector<double> dtf_m, dtf_i;
  std::vector<Vec3> built;

  explicit Pile(std::uint64_t seed, std::size_t n = 400) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0), u11(-1.0, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      Vec3 x(box.lx * u01(rng), box.ly * u01(rng), 3.0 * u11(rng));
      Vec3 v(u11(rng), u11(rng), u11(rng));
      if (k % 8 == 1) x.x() = u01(rng) < 0.5 ? 0.005 * u01(rng) : box.lx - 0.005 * u01(rng);
      if (k % 8 == 5) x.y() = u01(rng) < 0.5 ? 0.005 * u01(rng) : box.ly - 0.005 * u01(rng);
      p.add(k + 1, chute::core::Species::fine, false, 0.5, 1.0, x);
      if (k % 4 != 0) v *= 2.0;
      p.velocity[k] = v;
      p.angular_velocity[k] = Vec3(u11(rng), u11(rng), u11(rng));
      p.force[k] = Vec3(u11(rng), u11(rng), u11(rng)) * 100.0;
      p.torque[k] = Vec3(u11(rng), u11(rng), u11(rng)) * 10.0;
      p.frozen[k] = u01(rng) < 0.05;
      p.radius[k] = 0.5 + 0.1 * u01(rng);
      p.mass[k] = 1.0 + u01(rng);
      p.image_x[k] = static_cast<std::int32_t>(k % 5) - 2;
      p.image_y[k] = static_cast<std::int32_t>(k % 3) - 1;
      dtf_m.push_back(0.5 * dt / p.mass[k]);
      dtf_i.push_back(0.5 * dt / (0.4 * p.mass[k] * p.radius[k] * p.radius[k]));
    }
    p.position[17].y() = std::numeric_limits<double>::quiet_NaN();
    // The positions at the last build, placed around where one pass leaves the particles:
    // one in 16 within 20 % of skin/2 = 0.075 on either side, one in 16 within 2 %, the
    // others hardly moved (so a group's sum is its moved particle's).
    Pile after = *this;
    const KickDrift one_pass = after.pass(false, false);
    for (std::size_t k = 0; k < n; ++k) one_pass.one(k);
    for (std::size_t k = 0; k < n; ++k) {
      const double r = k % 16 == 3   ? 0.075 * (0.8 + 0.4 * u01(rng))
                       : k % 16 == 7 ? 0.075 * (1.0 + 0.02 * u11(rng))
                                     : 0.001 * u01(rng);
      Vec3 dir(u11(rng), u11(rng), u11(rng));
      dir.normalize();
      built.push_back(after.p.position[k] - r * dir);
    }
  }

  KickDrift pass(bool closing, bool check) {
    return {ParticleArrays(p, dtf_m, dtf_i), closing, dt, box.lx, box.ly,
            check ? built.data() : nullptr, SkinCheck(box, skin)};
  }
};

void require_same(const Particles& a, const Particles& b) {
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("particle " << k);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(same_bits(a.position[k][c], b.position[k][c]));
      REQUIRE(same_bits(a.velocity[k][c], b.velocity[k][c]));
      REQUIRE(same_bits(a.angular_velocity[k][c], b.angular_velocity[k][c]));
    }
    REQUIRE(a.image_x[k] == b.image_x[k]);
    REQUIRE(a.image_y[k] == b.image_y[k]);
  }
}

}  // namespace

TEST_CASE("kick and drift: both builds give KickDrift::one's bits, wraps and rebuild flag",
          "[core]") {
  if (!chute::core::batch_has_avx2()) WARN("this CPU (or build) has no AVX2: the baseline build only");
  std::size_t moved_ranges = 0, still_ranges = 0, wrapped = 0;
  for (const bool closing : {false, true})
    for (const bool check : {false, true})
      for (const auto& [name, kick_drift] : chute::test::simd_builds<KickDriftFunction>(
               chute::core::generic::kick_drift, chute::core::avx2::kick_drift)) {
        INFO("build " << name << ", closing kick " << closing << ", check " << check);
        Pile expected(3), got(3);
        const KickDrift e = expected.pass(closing, check), g = got.pass(closing, check);
        std::size_t first = 0, length = 1;
        while (first < got.p.size()) {
          const std::size_t last = std::min(got.p.size(), first + length);
          bool expect_moved = false;
          for (std::size_t k = first; k < last; ++k) expect_moved |= e.one(k);
          const bool moved = kick_drift(g, first, last);
          REQUIRE(moved == expect_moved);
          if (check) (moved ? moved_ranges : still_ranges) += 1;
          first = last;
          length = length % 13 + 1;
        }
        require_same(expected.p, got.p);
        const Pile start(3);
        for (std::size_t k = 0; k < got.p.size(); ++k)
          wrapped += got.p.image_x[k] != start.p.image_x[k] || got.p.image_y[k] != start.p.image_y[k];
      }
  // the inputs reach what they are meant to: both answers of the check, and wraps
  CHECK(moved_ranges > 20);
  CHECK(still_ranges > 20);
  CHECK(wrapped > 50);
}

TEST_CASE("kick and drift: the closing kick alone is ParticleArrays' kick, frozen ones kept",
          "[core]") {
  for (const auto& [name, closing_kick] : chute::test::simd_builds<ClosingKickFunction>(
           chute::core::generic::closing_kick, chute::core::avx2::closing_kick)) {
    INFO("build " << name);
    Pile expected(5), got(5);
    const ParticleArrays e(expected.p, expected.dtf_m, expected.dtf_i);
    const ParticleArrays g(got.p, got.dtf_m, got.dtf_i);
    std::size_t first = 0, length = 1;
    while (first < got.p.size()) {
      const std::size_t last = std::min(got.p.size(), first + length);
      for (std::size_t k = first; k < last; ++k)
        if (!expected.p.frozen[k]) e.kick_velocity(k), e.kick_spin(k);
      closing_kick(g, first, last);
      first = last;
      length = length % 13 + 1;
    }
    require_same(expected.p, got.p);
    const Pile start(5);
    for (std::size_t k = 0; k < got.p.size(); ++k)
      if (got.p.frozen[k]) REQUIRE(got.p.velocity[k] == start.p.velocity[k]);
  }
}
