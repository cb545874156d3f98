// The contact kernel on four contacts at once, in SIMD lanes.
//
// Lane l computes exactly the operations of evaluate_contact (core/contact_kernel.hpp) on
// contact l, in the same order: IEEE add, subtract, multiply, divide and square root round
// the same in a vector lane as in a scalar register, fabs is the same sign-bit clear, and
// each branch of the scalar kernel becomes a per-lane select between results computed the
// scalar way (lanes that did not take a branch compute garbage that is never selected).
// No fused multiply-add is used. So every lane's force, torque and history are bit for bit
// the scalar kernel's, which the golden-digest tests check on both paths.
#pragma once

#include "core/contact_kernel.hpp"

namespace chute::core {

inline constexpr int kContactLanes = 4;

// Four contacts side by side: index [component][lane]. Inputs as evaluate_contact's
// arguments; h is updated in place; f, tor and half_overlap as in ContactResult.
struct ContactLanes {
  alignas(32) double d[3][kContactLanes];
  alignas(32) double rsq[kContactLanes];
  alignas(32) double radsum[kContactLanes];
  alignas(32) double vr[3][kContactLanes];
  alignas(32) double wr[3][kContactLanes];
  alignas(32) double eta_n[kContactLanes];
  alignas(32) double h[3][kContactLanes];
  alignas(32) double f[3][kContactLanes];
  alignas(32) double tor[3][kContactLanes];
  alignas(32) double half_overlap[kContactLanes];
};

// The instruction set the engine's contact kernel runs with in this process: "avx" where
// the CPU has AVX and CHUTE_KERNEL is not "portable", else "portable" (the scalar kernel).
// Decided once; part of the build info, so of every run id.
const char* contact_kernel_isa();
bool contact_lanes_enabled();

// evaluate_contact on the four lanes of b. Requires contact_lanes_enabled().
void evaluate_contacts_lanes(const ContactCoefficients& c, ContactLanes& b, bool setup);

}  // namespace chute::core
