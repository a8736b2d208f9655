// The sweep in AVX2 (VEX) encoding, built with -mavx2: the same 4-wide operations as the
// portable kernel with fewer register copies, so the same bits.
#include <algorithm>
#include <cmath>

#include "spring_sweep.h"

#if defined(__AVX2__)
#include <immintrin.h>

namespace mimic::sweep {

namespace {
#include "spring_sweep_body.inc"
}  // namespace

Kernel avx2Kernel() {
  return thisKernel();
}

}  // namespace mimic::sweep

#else

namespace mimic::sweep {

Kernel avx2Kernel() {
  return {};
}

}  // namespace mimic::sweep

#endif
