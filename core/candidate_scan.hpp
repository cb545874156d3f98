// The batched pair path's distance test: which candidates of a block touch.
//
// For each candidate k of [first, last) it computes the separation d = x_i - x_j (minimum
// image) and |d|^2 exactly as PeriodicSeparation does, and decides touching as
// !(|d|^2 >= (r_i + r_j)^2), as the fused path does (a NaN counts as touching). A
// touching candidate is listed: its index goes to listed[n] and its separation to the
// batch's d0, d1, d2, rsq at n. A candidate whose flag changes goes through ContactFlags.
//
// Built for the baseline target and, on x86-64, for AVX2 and AVX-512F with the same bits:
// the AVX2 build tests four candidates per instruction, the AVX-512 one eight, loading each
// one's positions and transposing them into one vector per component (each lane's
// subtraction, comparison, select, product and sum is the scalar one). The CPU picks at
// run time, as for the contact law (core/contact_batch.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/contact_batch.hpp"
#include "core/neighbor_list.hpp"

namespace chute::core {

// A candidate's touching flag, as both pair paths keep it: rewritten only when the contact
// opens or closes, which is rare, so one well-predicted branch per candidate (the flag
// alone, a third of the candidates at random, would be a poor one). The change is
// recorded for the gather's touching lists, and an opened contact's spring is forgotten:
// an open pair's spring is always zero.
struct ContactFlags {
  std::uint8_t* touching;
  double* spring;  // three per candidate
  std::vector<std::uint32_t>* changed;
  void update(std::size_t k, bool touches) const {
    const unsigned was_touching = touching[k];
    if (was_touching == static_cast<unsigned>(touches)) return;
    touching[k] = touches;
    changed->push_back(static_cast<std::uint32_t>(k));
    if (was_touching) {
      double* h = spring + 3 * k;
      h[0] = h[1] = h[2] = 0.0;
    }
  }
};

struct CandidateScan {
  const double* x;                // positions, three doubles per particle
  const std::int32_t* offsets;    // per candidate k: 3 i at [2k], 3 j at [2k + 1]
  const double* reach_sq;         // per candidate: (r_i + r_j) * (r_i + r_j)
  PeriodicSeparation separation;  // the box
  ContactFlags flags;             // per candidate, updated
};

// Scans candidates [first, last), last - first <= ContactBatch::kCapacity, filling lanes
// from 0; returns how many were listed.
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed);

// The builds themselves, for the tests that compare them.
namespace generic {
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed);
}
namespace avx2 {  // call only where batch_has_avx2()
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed);
}
namespace avx512 {  // call only where batch_has_avx512()
std::size_t scan_candidates(const CandidateScan& s, std::size_t first, std::size_t last,
                            ContactBatch& b, std::uint32_t* listed);
}

// One candidate, for both builds (the AVX2 one for a block's last few).
inline std::size_t scan_one(const CandidateScan& s, std::size_t k, std::size_t n,
                            ContactBatch& b, std::uint32_t* listed) {
  const double* xi = s.x + s.offsets[2 * k];
  const double* xj = s.x + s.offsets[2 * k + 1];
  double d[3];
  d[0] = minimum_image(xi[0] - xj[0], s.separation.lx, s.separation.half_lx,
                       s.separation.low_x);
  d[1] = minimum_image(xi[1] - xj[1], s.separation.ly, s.separation.half_ly,
                       s.separation.low_y);
  d[2] = xi[2] - xj[2];
  const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const bool touches = !(rsq >= s.reach_sq[k]);  // NaN counts, as in the fused path
  b.d0[n] = d[0], b.d1[n] = d[1], b.d2[n] = d[2], b.rsq[n] = rsq;
  listed[n] = static_cast<std::uint32_t>(k);
  s.flags.update(k, touches);
  return n + touches;
}

}  // namespace chute::core
