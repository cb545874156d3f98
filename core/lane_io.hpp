// The batched pair path's copies between the engine's arrays and the contact law's lanes
// (core/contact_batch.hpp): each listed pair's inputs into its lane (its reach, damping,
// relative motion and spring), and each lane's results back to the pair (its spring and
// its slot of results for the gather).
//
// Built for the baseline target and, on x86-64, for AVX2 with the same bits: the AVX2 build
// moves four pairs at a time, loading each one's three-vectors and transposing them into
// one vector per component (and back), with each lane's subtraction, product and sum the
// scalar one. The fill has an AVX-512 build too (core/lane_io_avx512.cpp), which needs the
// wider register file. The CPU picks at run time, as for the contact law.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/contact_batch.hpp"
#include "core/neighbor_list.hpp"
#include "core/state.hpp"

namespace chute::core {

struct LaneIO {
  const PairRecord* pair;
  const Vec3* v;       // velocities
  const Vec3* w;       // angular velocities
  const double* r;     // radii
  double* spring;      // three per pair
  ContactResult* slot; // one per pair
};

// A pair's relative motion as the contact law takes it: vr = v_i - v_j and
// wr = r_i w_i + r_j w_j.
inline void relative_motion(const LaneIO& io, std::uint32_t i, std::uint32_t j, double vr[3],
                            double wr[3]) {
  const Vec3* v = io.v;
  const Vec3* w = io.w;
  const double* r = io.r;
  vr[0] = v[i].x() - v[j].x(), vr[1] = v[i].y() - v[j].y(), vr[2] = v[i].z() - v[j].z();
  wr[0] = r[i] * w[i].x() + r[j] * w[j].x();
  wr[1] = r[i] * w[i].y() + r[j] * w[j].y();
  wr[2] = r[i] * w[i].z() + r[j] * w[j].z();
}

// Lane m from pair listed[m], and back: the scalar copies, for both builds.
inline void fill_lane(const LaneIO& io, const std::uint32_t* listed, std::size_t m,
                      ContactBatch& b) {
  const std::uint32_t k = listed[m];
  const PairRecord& pr = io.pair[k];
  b.radsum[m] = pr.radsum;
  b.eta_n[m] = pr.eta_n;
  double vr[3], wr[3];
  relative_motion(io, pr.i, pr.j, vr, wr);
  b.vr0[m] = vr[0], b.vr1[m] = vr[1], b.vr2[m] = vr[2];
  b.wr0[m] = wr[0], b.wr1[m] = wr[1], b.wr2[m] = wr[2];
  const double* h = io.spring + 3 * k;
  b.h0[m] = h[0], b.h1[m] = h[1], b.h2[m] = h[2];
}
inline void drain_lane(const LaneIO& io, const std::uint32_t* listed, std::size_t m,
                       const ContactBatch& b) {
  const std::uint32_t k = listed[m];
  double* h = io.spring + 3 * k;
  h[0] = b.h0[m], h[1] = b.h1[m], h[2] = b.h2[m];
  ContactResult& out = io.slot[k];
  out.f[0] = b.f0[m], out.f[1] = b.f1[m], out.f[2] = b.f2[m];
  out.tor[0] = b.t0[m], out.tor[1] = b.t1[m], out.tor[2] = b.t2[m];
  out.half_overlap = b.half_overlap[m];
}

// Lanes [0, n) from pairs listed[0, n): radsum, eta_n, vr, wr, h (the scan wrote d, rsq).
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b);
// Lanes [0, n) back to pairs listed[0, n): their springs and slots.
void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b);

// The builds themselves, for the tests that compare them.
namespace generic {
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b);
void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b);
}  // namespace generic
namespace avx2 {  // call only where batch_has_avx2()
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b);
void drain_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n,
                 const ContactBatch& b);
}  // namespace avx2
namespace avx512 {  // call only where batch_has_avx512(); the drain is AVX2's
void fill_lanes(const LaneIO& io, const std::uint32_t* listed, std::size_t n, ContactBatch& b);
}  // namespace avx512

}  // namespace chute::core
