// The contact law over a batch of touching pairs at once, in SIMD lanes.
//
// The same operations as evaluate_contact (core/contact_kernel.hpp), in the same order,
// on each lane: IEEE addition, multiplication, division and square root round the same in
// a vector lane as in a scalar register, and both sides of every branch are computed and
// the taken one selected, so each pair's result is the scalar kernel's to the bit (the
// tests compare them bit for bit, branch by branch). No fused multiply-add: the build's
// -ffp-contract=off holds for vector code too.
#pragma once

#include <cstddef>

#include "core/contact_kernel.hpp"

namespace chute::core {

// Structure of arrays of up to kCapacity pairs. Inputs as evaluate_contact takes them;
// the history is updated in place (unless setup) and the results are written to the
// output arrays. Lanes past the batch's size may hold anything: their results are junk.
struct ContactBatch {
  static constexpr std::size_t kCapacity = 256;
  // Sizes round up to this: a multiple of every build's vector width (8 doubles for
  // AVX-512, 4 for AVX2 and the baseline).
  static constexpr std::size_t kLanes = 8;
  alignas(64) double d0[kCapacity], d1[kCapacity], d2[kCapacity], rsq[kCapacity];
  alignas(64) double radsum[kCapacity], eta_n[kCapacity];
  alignas(64) double vr0[kCapacity], vr1[kCapacity], vr2[kCapacity];
  alignas(64) double wr0[kCapacity], wr1[kCapacity], wr2[kCapacity];
  alignas(64) double h0[kCapacity], h1[kCapacity], h2[kCapacity];
  alignas(64) double f0[kCapacity], f1[kCapacity], f2[kCapacity];
  alignas(64) double t0[kCapacity], t1[kCapacity], t2[kCapacity];
  alignas(64) double half_overlap[kCapacity];
};

// Evaluates lanes [0, n) of the batch, n rounded up to a multiple of kLanes (at most
// kCapacity). Picks the widest instruction set the CPU has at load time (same bits):
// AVX-512, AVX2 or the baseline.
void evaluate_contact_batch(const ContactCoefficients& c, ContactBatch& b, std::size_t n,
                            bool setup);

// The builds themselves, for the tests that compare them with the scalar kernel.
namespace generic {
void evaluate(const ContactCoefficients& c, ContactBatch& b, std::size_t n, bool setup);
}
namespace avx2 {  // call only where batch_has_avx2()
void evaluate(const ContactCoefficients& c, ContactBatch& b, std::size_t n, bool setup);
}
namespace avx512 {  // call only where batch_has_avx512()
void evaluate(const ContactCoefficients& c, ContactBatch& b, std::size_t n, bool setup);
}
// Whether this build has the AVX2 bodies and this CPU can run them (and the environment
// variable CHUTE_SIMD, if set, allows them). Every engine unit with wide builds asks this.
bool batch_has_avx2();
// The same for the AVX-512 bodies (the contact law's, the distance test's and the lanes'
// fill): AVX-512F, and VL, which gives 128- and 256-bit instructions the 32 registers.
bool batch_has_avx512();
// The widest set in use: "avx512", "avx2" or "baseline". CHUTE_SIMD=baseline|avx2|avx512
// caps it (same bits; only the speed changes); any other value is an error.
const char* simd_in_use();

// Marks a function to compile for AVX2 (never FMA) in a file built for the baseline
// target: unlike -mavx2 on the whole file, it leaves every inline function the file shares
// with baseline code (the standard library's, the engine's headers') in baseline
// instructions, whichever copy the linker keeps.
#define CHUTE_AVX2 __attribute__((target("avx2")))
// The same for AVX-512F and VL (where the CPU has them: batch_has_avx512()).
#define CHUTE_AVX512 __attribute__((target("avx512f,avx512vl")))

}  // namespace chute::core
