// The sweep with AVX-512, built with -mavx512f: the vertex integration runs four vertices per
// register, each lane doing the portable kernel's operations, so the same bits.
#include <algorithm>
#include <cmath>

#include "spring_sweep.h"

#if defined(__AVX512F__)
#include <immintrin.h>

namespace mimic::sweep {

namespace {
#include "spring_sweep_body.inc"
}  // namespace

Kernel avx512Kernel() {
  return thisKernel();
}

}  // namespace mimic::sweep

#else

namespace mimic::sweep {

Kernel avx512Kernel() {
  return {};
}

}  // namespace mimic::sweep

#endif
