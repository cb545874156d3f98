// The gather of core/contact_gather.hpp: one particle's sums by hand, and every build (the
// baseline target's and, where this CPU has it, AVX2) against the baseline, bit for bit:
// forces, torques, the refilled touching lists, the wall's springs and flags, over ranges
// that start and end anywhere, with frozen particles, stale lists, particles touching the
// wall, contacts with the wall that just opened, and a NaN slot.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "core/contact_gather.hpp"
#include "support/simd_builds.hpp"

using chute::core::ContactCoefficients;
using chute::core::ContactGather;
using chute::core::ContactResult;
using chute::core::GatherEntry;
using chute::core::ParticleArrays;
using chute::core::Particles;
using chute::core::Vec3;
using chute::test::same_bits;

namespace {

using GatherFunction = void (*)(const ContactGather&, std::size_t, std::size_t);

const ContactCoefficients kCoef{2.0e5, 2.0e5 * 2.0 / 7.0, 0.5, 1.2, 0.0, 5e-5};

// Particles above a wall at z = 0, each with the entries of its random pairs (in a random
// order, as the gather takes them as given), some of those touching.
struct Contacts {
  Particles p;
  std::vector<double> dtf_m, dtf_i;
  std::vector<std::uint32_t> start;
  std::vector<GatherEntry> entries, touching_entries;
  std::vector<std::uint32_t> count;
  std::vector<std::uint8_t> stale, touching;
  std::vector<ContactResult> slots;
  std::vector<Vec3> wall_spring;
  std::vector<std::uint8_t> wall_on;

  explicit Contacts(std::uint64_t seed, std::size_t n = 300, std::size_t pairs = 700) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0), u11(-1.0, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double r = 0.5 + 0.1 * u01(rng);
      // a third of them within their radius of the wall
      const double z = k % 3 == 0 ? r * u01(rng) : r + 3.0 * u01(rng);
      p.add(k + 1, chute::core::Species::fine, u01(rng) < 0.05, r, 1.0 + u01(rng),
            Vec3(5.0 * u01(rng), 5.0 * u01(rng), z));
      p.velocity[k] = Vec3(u11(rng), u11(rng), u11(rng));
      p.angular_velocity[k] = Vec3(u11(rng), u11(rng), u11(rng));
      dtf_m.push_back(1.0), dtf_i.push_back(1.0);
      // springs of wall contacts, some of which have just opened
      wall_on.push_back(u01(rng) < 0.5);
      wall_spring.push_back(wall_on.back() ? Vec3(Vec3(u11(rng), u11(rng), 0.0) * 1e-4) : Vec3::Zero());
    }
    std::vector<std::vector<GatherEntry>> of(n);
    for (std::uint32_t s = 0; s < pairs; ++s) {
      const std::uint32_t i = static_cast<std::uint32_t>(rng() % n);
      std::uint32_t j = static_cast<std::uint32_t>(rng() % (n - 1));
      j += j >= i;
      of[i].push_back({s, 0});
      of[j].push_back({s, 1});
      ContactResult c;
      for (int q = 0; q < 3; ++q) c.f[q] = 100.0 * u11(rng), c.tor[q] = 10.0 * u11(rng);
      c.half_overlap = 1e-3 * u01(rng);
      slots.push_back(c);
      touching.push_back(u01(rng) < 0.6);
    }
    if (pairs > 5) {
      slots[5].f[1] = std::numeric_limits<double>::quiet_NaN();
      touching[5] = 1;
    }
    start.push_back(0);
    for (auto& list : of) {
      std::shuffle(list.begin(), list.end(), rng);
      entries.insert(entries.end(), list.begin(), list.end());
      start.push_back(static_cast<std::uint32_t>(entries.size()));
    }
    // the touching lists as the last step left them; then a tenth of the pairs open or
    // close, and their particles' lists are stale
    touching_entries.resize(entries.size());
    count.assign(n, 0);
    stale.assign(n, 1);
    const ContactGather g = gather();
    for (std::size_t k = 0; k < n; ++k) g.refill(k);
    for (std::size_t s = 0; s < pairs; s += 10) touching[s] ^= 1;
    for (std::size_t k = 0; k < n; ++k)
      for (std::uint32_t q = start[k]; q < start[k + 1]; ++q)
        if (entries[q].slot % 10 == 0) stale[k] = 1;
  }

  ContactGather gather() {
    return {.a = ParticleArrays(p, dtf_m, dtf_i),
            .start = start.data(),
            .entries = entries.data(),
            .touching_entries = touching_entries.data(),
            .count = count.data(),
            .stale = stale.data(),
            .touching = touching.data(),
            .slot = slots.data(),
            .wall_spring = wall_spring.data(),
            .wall_on = wall_on.data(),
            .coef = kCoef,
            .has_wall = true,
            .wall_z = 0.0,
            .gx = 0.3,
            .gy = -0.1,
            .gz = -9.81,
            .setup = false};
  }
};

void require_same(const Contacts& a, const Contacts& b) {
  for (std::size_t k = 0; k < a.p.size(); ++k) {
    INFO("particle " << k);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(same_bits(a.p.force[k][c], b.p.force[k][c]));
      REQUIRE(same_bits(a.p.torque[k][c], b.p.torque[k][c]));
      REQUIRE(same_bits(a.wall_spring[k][c], b.wall_spring[k][c]));
    }
    REQUIRE(a.wall_on[k] == b.wall_on[k]);
    REQUIRE(a.stale[k] == b.stale[k]);
    REQUIRE(a.count[k] == b.count[k]);
    for (std::uint32_t q = 0; q < a.count[k]; ++q) {
      REQUIRE(a.touching_entries[a.start[k] + q].slot == b.touching_entries[b.start[k] + q].slot);
      REQUIRE(a.touching_entries[a.start[k] + q].is_j == b.touching_entries[b.start[k] + q].is_j);
    }
  }
}

}  // namespace

TEST_CASE("contact gather: one particle's force and torque, summed by hand", "[core]") {
  for (const auto& [name, gather] : chute::test::simd_builds<GatherFunction>(
           chute::core::generic::gather_contacts, chute::core::avx2::gather_contacts)) {
    INFO("build " << name);
    Contacts c(1, 2, 2);
    // particle 0: i of slot 0, j of slot 1, both touching; mass 2, radius 0.5, off the wall
    c.p.mass[0] = 2.0, c.p.radius[0] = 0.5, c.p.frozen[0] = 0, c.p.position[0].z() = 4.0;
    c.wall_on[0] = 0;
    c.entries[0] = {0, 0}, c.entries[1] = {1, 1};
    c.start = {0, 2, 4};
    c.touching = {1, 1};
    c.stale = {1, 1};
    c.slots[0] = {{1.0, 2.0, 3.0}, {0.5, -1.0, 2.0}, 0.25};
    c.slots[1] = {{0.5, 0.5, -1.0}, {1.0, 1.0, 1.0}, 0.125};
    gather(c.gather(), 0, 1);
    const double m = 2.0, gx = 0.3, gy = -0.1, gz = -9.81;
    CHECK(c.p.force[0] == Vec3((1.0 - 0.5) + m * gx, (2.0 - 0.5) + m * gy, (3.0 + 1.0) + m * gz));
    // torque: -(r - h) tor on each side, h the half overlap
    CHECK(c.p.torque[0] == Vec3(-0.25 * 0.5 - 0.375 * 1.0, 0.25 * 1.0 - 0.375 * 1.0,
                                -0.25 * 2.0 - 0.375 * 1.0));
    CHECK(c.count[0] == 2);
    CHECK(c.stale[0] == 0);
  }
}

TEST_CASE("contact gather: every build gives the baseline build's bits", "[core]") {
  if (!chute::core::batch_has_avx2()) WARN("this CPU (or build) has no AVX2: the baseline build only");
  const Contacts start(7);
  const std::size_t n = start.p.size();
  for (const auto& [name, gather] : chute::test::simd_builds<GatherFunction>(
           chute::core::generic::gather_contacts, chute::core::avx2::gather_contacts)) {
    INFO("build " << name);
    std::mt19937_64 rng(3);
    for (int rep = 0; rep < 20; ++rep) {
      const std::size_t first = rep == 0 ? 0 : rng() % n;
      const std::size_t last = rep == 0 ? n : first + rng() % (n - first + 1);
      INFO("particles " << first << " to " << last);
      Contacts expect = start, got = start;
      chute::core::generic::gather_contacts(expect.gather(), first, last);
      gather(got.gather(), first, last);
      require_same(expect, got);
    }
  }
}

TEST_CASE("contact gather: with no pairs at all, gravity and the wall alone", "[core]") {
  for (const auto& [name, gather] : chute::test::simd_builds<GatherFunction>(
           chute::core::generic::gather_contacts, chute::core::avx2::gather_contacts)) {
    INFO("build " << name);
    Contacts c(5, 40, 0);
    // no slots: the array's data() is null (in libstdc++), as the engine's is before any
    // pair is listed, and no build may touch it
    Contacts expect = c;
    chute::core::generic::gather_contacts(expect.gather(), 0, 40);
    gather(c.gather(), 0, 40);
    require_same(expect, c);
    for (std::size_t k = 0; k < 40; ++k)
      if (!c.p.frozen[k] && c.p.position[k].z() >= c.p.radius[k])
        CHECK(c.p.force[k] == Vec3(c.p.mass[k] * 0.3, c.p.mass[k] * -0.1, c.p.mass[k] * -9.81));
  }
}
