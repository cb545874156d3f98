// evaluate_contact_batch's body built for AVX2 (this file is compiled with -mavx2, never
// -mfma, when the compiler targets x86-64; see core/CMakeLists.txt).
#define CHUTE_BATCH_NAMESPACE avx2
#define CHUTE_BATCH_WIDTH 4
#include "core/contact_batch_lanes.hpp"
