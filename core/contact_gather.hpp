// The gather: each particle's force and torque, summed from its touching contacts' slots
// in its entries' fixed order (increasing partner id), then the flat wall's contact, then
// gravity. The fixed order is what makes the sums, and so the trajectory, independent of
// threads and memory order (README, Determinism).
//
// Built for the baseline target and, on x86-64, for AVX2 with the same bits: the AVX2
// build keeps a particle's three force components (and its three torque components) in
// one vector, so each contact costs one product and one sum per vector instead of one per
// component pair, each lane's the scalar one. The CPU picks at run time, as for the
// contact law (core/contact_batch.hpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/contact_kernel.hpp"
#include "core/kick_drift.hpp"

namespace chute::core {

// Where a particle's gather finds one of its contacts: the pair slot and which side of the
// pair it is on (the force on j is minus the slot's force).
struct GatherEntry {
  std::uint32_t slot;
  std::uint32_t is_j;
};

// An entry's force on its particle is kEntrySide[is_j] times the slot's: multiplying by -1
// and adding is subtracting, bit for bit, and costs no branch on the side, which is random.
inline constexpr double kEntrySide[2] = {1.0, -1.0};

struct ContactGather {
  ParticleArrays a;
  const std::uint32_t* start;       // per particle: its entries from start[k] to start[k + 1]
  const GatherEntry* entries;       // every listed pair's, two per pair
  GatherEntry* touching_entries;    // per particle from start[k]: its touching entries, in order
  std::uint32_t* count;             // how many of those there are
  std::uint8_t* stale;              // per particle: whether its touching entries need a refill
  const std::uint8_t* touching;     // per pair
  const ContactResult* slot;        // per pair: the contact law's result, where touching
  Vec3* wall_spring;                // per particle: the wall contact's spring
  std::uint8_t* wall_on;            // per particle: whether it touches the wall
  ContactCoefficients coef;
  bool has_wall;
  double wall_z;
  double gx, gy, gz;
  bool setup;

  // Particle k's touching entries taken again from all of its entries (one of its pairs
  // opened or closed in this step's pair phase): about 1 % of the particles per step, yet
  // 5 % of the time at alpha = 8, where a coarse particle has a hundred entries. Kept out of
  // the gather's loop (as is the wall's contact below, marked cold as well: it is rarer),
  // which then holds its pointers in registers.
  __attribute__((noinline)) void refill(std::size_t k) const {
    std::uint32_t n = 0;
    GatherEntry* out = touching_entries + start[k];
    for (std::uint32_t q = start[k]; q < start[k + 1]; ++q)
      if (touching[entries[q].slot]) out[n++] = entries[q];
    count[k] = n;
    stale[k] = 0;
  }

  // Particle k's contact with the flat wall at wall_z, if it touches it: true and its
  // result in c. Otherwise false, and a contact that just opened forgets its spring (an
  // open one's is zero).
  bool wall_contact(std::size_t k, ContactResult& c) const {
    const double rk = a.radius[k];
    const double dz = a.x[k].z() - wall_z;
    if (dz < rk) {
      touch_wall(k, dz, rk, c);
      return true;
    }
    if (wall_on[k]) open_wall(k);
    return false;
  }
  __attribute__((noinline, cold)) void touch_wall(std::size_t k, double dz, double rk,
                                                  ContactResult& c) const {
    wall_on[k] = 1;
    const double d[3] = {0.0, 0.0, dz};
    const Vec3& vk = a.v[k];
    const Vec3& wk = a.w[k];
    const double vr[3] = {vk.x(), vk.y(), vk.z()};
    const double wr[3] = {rk * wk.x(), rk * wk.y(), rk * wk.z()};
    const double eta = coef.damping_factor * std::sqrt(a.mass[k] * coef.k_n);
    evaluate_contact(coef, d, dz * dz, rk, vr, wr, eta, wall_spring[k].data(), setup, c);
  }
  __attribute__((noinline, cold)) void open_wall(std::size_t k) const {
    wall_on[k] = 0;
    double* h = wall_spring[k].data();
    h[0] = h[1] = h[2] = 0.0;
  }
};

// Particles [first, last): their force and torque (zero for frozen ones).
void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last);

// The builds themselves, for the tests that compare them.
namespace generic {
void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last);
}
namespace avx2 {  // call only where batch_has_avx2()
void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last);
}

}  // namespace chute::core
