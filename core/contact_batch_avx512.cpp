// evaluate_contact_batch's body built for AVX-512F, eight lanes per vector (this file is
// compiled with -mavx512f, never -mfma, when the compiler targets x86-64; see
// core/CMakeLists.txt).
#define CHUTE_BATCH_NAMESPACE avx512
#define CHUTE_BATCH_WIDTH 8
#include "core/contact_batch_lanes.hpp"
