// The sweep in SSE2 (every x86-64) or plain C++ (other architectures): the baseline every other
// kernel must match bit for bit.
#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "spring_sweep.h"

namespace mimic::sweep {

namespace {
#include "spring_sweep_body.inc"
}  // namespace

Kernel portableKernel() {
  return thisKernel();
}

}  // namespace mimic::sweep
