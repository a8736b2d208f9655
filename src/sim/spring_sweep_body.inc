// The sweep kernel's body, included by each spring_sweep_<isa>.cpp inside an anonymous
// namespace (so every instruction set gets its own copy and no inline function is shared
// between translation units compiled with different flags). Needs <algorithm>, <cmath>, the
// intrinsics headers of the target and spring_sweep.h included before.

// Four floats in one register where the target has SSE2 (every x86-64), four scalars elsewhere.
// Either way each lane is one IEEE single operation, so both give the same bits. Used as one
// vertex (x, y, z, w = 0: a position, velocity or force is one 16-byte load) or as one lane
// per spring.
#if defined(__SSE2__)
struct F4 {
  __m128 v;
};
inline F4 load4(const float* p) {
  return {_mm_loadu_ps(p)};
}
inline void store4(float* p, F4 a) {
  _mm_storeu_ps(p, a.v);
}
inline F4 splat(float x) {
  return {_mm_set1_ps(x)};
}
inline F4 operator+(F4 a, F4 b) {
  return {_mm_add_ps(a.v, b.v)};
}
inline F4 operator-(F4 a, F4 b) {
  return {_mm_sub_ps(a.v, b.v)};
}
inline F4 operator*(F4 a, F4 b) {
  return {_mm_mul_ps(a.v, b.v)};
}
inline F4 sqrt4(F4 a) {
  return {_mm_sqrt_ps(a.v)};
}
template <int L>
inline F4 lane(F4 a) {
  return {_mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(L, L, L, L))};
}
// (a.x b.x + a.y b.y) + a.z b.z, the order of the scalar expression.
inline float dot3(F4 a, F4 b) {
  const __m128 m = _mm_mul_ps(a.v, b.v);
  const __m128 xy = _mm_add_ss(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 1, 1, 1)));
  return _mm_cvtss_f32(_mm_add_ss(xy, _mm_movehl_ps(m, m)));
}
inline void transpose(F4& r0, F4& r1, F4& r2, F4& r3) {
  _MM_TRANSPOSE4_PS(r0.v, r1.v, r2.v, r3.v);
}
// Lanes where len > 0 get value / len, the others exactly 0 (and no division by zero).
inline F4 overPositive(F4 value, F4 len) {
  const __m128 ok = _mm_cmpgt_ps(len.v, _mm_setzero_ps());
  const __m128 den = _mm_or_ps(_mm_and_ps(ok, len.v), _mm_andnot_ps(ok, _mm_set1_ps(1.0f)));
  return {_mm_and_ps(ok, _mm_div_ps(value.v, den))};
}
#else
struct F4 {
  float v[4];
};
template <typename Op>
inline F4 map(F4 a, F4 b, Op op) {
  return {{op(a.v[0], b.v[0]), op(a.v[1], b.v[1]), op(a.v[2], b.v[2]), op(a.v[3], b.v[3])}};
}
inline F4 load4(const float* p) {
  return {{p[0], p[1], p[2], p[3]}};
}
inline void store4(float* p, F4 a) {
  std::copy(a.v, a.v + 4, p);
}
inline F4 splat(float x) {
  return {{x, x, x, x}};
}
inline F4 operator+(F4 a, F4 b) {
  return map(a, b, [](float x, float y) { return x + y; });
}
inline F4 operator-(F4 a, F4 b) {
  return map(a, b, [](float x, float y) { return x - y; });
}
inline F4 operator*(F4 a, F4 b) {
  return map(a, b, [](float x, float y) { return x * y; });
}
inline F4 sqrt4(F4 a) {
  return {{std::sqrt(a.v[0]), std::sqrt(a.v[1]), std::sqrt(a.v[2]), std::sqrt(a.v[3])}};
}
template <int L>
inline F4 lane(F4 a) {
  return splat(a.v[L]);
}
inline float dot3(F4 a, F4 b) {
  return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2];
}
inline void transpose(F4& r0, F4& r1, F4& r2, F4& r3) {
  F4* r[4] = {&r0, &r1, &r2, &r3};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) std::swap(r[i]->v[j], r[j]->v[i]);
}
inline F4 overPositive(F4 value, F4 len) {
  F4 out;
  for (int i = 0; i < 4; ++i) out.v[i] = len.v[i] > 0.0f ? value.v[i] / len.v[i] : 0.0f;
  return out;
}
#endif

// One sweep over the springs in order of their smaller end a. When every spring whose smaller
// end is below vertex i has been summed, i's force is complete (a spring ending at i starts
// below i), so i is integrated right there while its data is still in cache, and the springs
// still to come only read vertices that have not moved yet: the same step as summing all
// forces first, in one pass over memory instead of three.
//
// Per spring: d = P_b - P_a, c = k (|d| - l0) / |d| (0 for |d| = 0), cd = c d, F_a += cd,
// F_b -= cd. A vertex's springs as the smaller end are consecutive, so their sum is kept in a
// register (`run`) and folded in once; the other ends are scattered. The accumulator holds
// minus the spring force, G = ((0 + cd) + cd') ... - run, so each scatter is one add with a
// memory operand (G_b += cd) rather than a load, a subtraction and a store; the force is then
// F = (F_ext + k_r (P0 - P) + k_n n n.(P0 - P)) - G, the same value as adding the spring
// forces (x - y is x + (-y), and negation is exact). Per vertex, symplectic Euler:
// v = (v + dt F / m) exp(-h dt / m), P += dt v, and G is cleared for the next step.
//
// Spring ends are stored as float offsets (4 i), so a position is one load with a scaled
// index, without a shift per end.
//
// sweepChunk() moves one step's cursor over one chunk of springs and integrates the vertices
// that chunk completes, in whole groups of four (the AVX-512 integration's width; the rest wait
// for the next chunk), except at the end of the sweep.
[[gnu::always_inline]] inline void sweepChunk(const Sweep& w, Cursor& c) {
  // Local restrict pointers: through the struct, every store would force the pointers to be
  // reloaded.
  float* __restrict X = w.x;
  float* __restrict V = w.v;
  float* __restrict G = w.f;
  const float* __restrict ext = w.ext;
  const float* __restrict rest = w.rest;
  const float* __restrict nrm = w.normal;
  const float* __restrict decay = w.decay;
  const float* __restrict dtm = w.dtInvMass;
  const uint32_t* __restrict A = w.a;
  const uint32_t* __restrict B = w.b;
  const float* __restrict K = w.k;
  const float* __restrict L0 = w.len0;
  const F4 kr = splat(w.kr), dt = splat(w.dt);
  const float kn = w.kn;
  const auto integrate = [&](size_t from, size_t to) __attribute__((always_inline)) {
    size_t i = from;
#if defined(__AVX512F__)
    // Four vertices per 512-bit register, each in its own 128-bit lane doing exactly the
    // operations of the 4-float loop below (in-lane shuffles only), so the same bits.
    const __m512i perLane = _mm512_set_epi32(3, 3, 3, 3, 2, 2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0);
    const __m512 kr16 = _mm512_set1_ps(w.kr), kn16 = _mm512_set1_ps(kn),
                 dt16 = _mm512_set1_ps(w.dt);
    const auto spread = [&](const float* p) __attribute__((always_inline)) {
      return _mm512_maskz_permutexvar_ps(0xFFFF, perLane, _mm512_maskz_loadu_ps(0x000F, p));
    };
    for (; i + 4 <= to; i += 4) {
      const size_t j = 4 * i;
      const __m512 x = _mm512_loadu_ps(X + j), n = _mm512_loadu_ps(nrm + j);
      const __m512 d = _mm512_sub_ps(_mm512_loadu_ps(rest + j), x);
      const __m512 m = _mm512_mul_ps(n, d);
      // dot3 per lane: (x + y) + z in the lane's first float.
      const __m512 dot = _mm512_add_ps(_mm512_add_ps(m, _mm512_maskz_permute_ps(0xFFFF, m, 0x55)),
                                       _mm512_maskz_permute_ps(0xFFFF, m, 0xAA));
      const __m512 along = _mm512_mul_ps(kn16, _mm512_maskz_permute_ps(0xFFFF, dot, 0x00));
      const __m512 feedback = _mm512_add_ps(
          _mm512_add_ps(_mm512_loadu_ps(ext + j), _mm512_mul_ps(kr16, d)), _mm512_mul_ps(along, n));
      const __m512 force = _mm512_sub_ps(feedback, _mm512_loadu_ps(G + j));
      const __m512 v = _mm512_mul_ps(
          _mm512_add_ps(_mm512_loadu_ps(V + j), _mm512_mul_ps(spread(dtm + i), force)),
          spread(decay + i));
      _mm512_storeu_ps(V + j, v);
      _mm512_storeu_ps(X + j, _mm512_add_ps(x, _mm512_mul_ps(dt16, v)));
      _mm512_storeu_ps(G + j, _mm512_setzero_ps());
    }
#endif
    for (; i < to; ++i) {
      const size_t j = 4 * i;
      const F4 x = load4(X + j), n = load4(nrm + j);
      const F4 d = load4(rest + j) - x;
      const F4 feedback = (load4(ext + j) + kr * d) + splat(kn * dot3(n, d)) * n;
      const F4 v = (load4(V + j) + splat(dtm[i]) * (feedback - load4(G + j))) * splat(decay[i]);
      store4(V + j, v);
      store4(X + j, x + dt * v);
      store4(G + j, splat(0.0f));
    }
  };
  uint32_t cur = c.cur;  // a float offset, like the spring ends
  F4 run = load4(c.run);
  const auto flush = [&]() __attribute__((always_inline)) {
    store4(G + cur, load4(G + cur) - run);
  };
  const auto apply = [&](uint32_t i, uint32_t j, F4 cd) __attribute__((always_inline)) {
    if (i != cur) {
      flush();
      cur = i;
      run = cd;
    } else {
      run = run + cd;
    }
    store4(G + j, load4(G + j) + cd);
  };
  const size_t end = std::min(c.s + kChunk, w.springs);
#if defined(__AVX2__)
  // Eight springs per round: two springs per 256-bit register (one per 128-bit half, each half
  // doing the 4-float loop's operations), so one square root and one division serve eight
  // springs. The divider's throughput per element doubles, and the transposes, subtractions
  // and products halve; the same bits as four at a time.
  for (size_t s = c.s; s < end; s += 8) {
    const uint32_t* a = A + s;
    const uint32_t* b = B + s;
    const auto pair = [&](uint32_t lo, uint32_t hi) __attribute__((always_inline)) {
      return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(X + lo)),
                                  _mm_loadu_ps(X + hi), 1);
    };
    // d0 = springs 0 | 4, d1 = 1 | 5, d2 = 2 | 6, d3 = 3 | 7.
    const __m256 d0 = _mm256_sub_ps(pair(b[0], b[4]), pair(a[0], a[4]));
    const __m256 d1 = _mm256_sub_ps(pair(b[1], b[5]), pair(a[1], a[5]));
    const __m256 d2 = _mm256_sub_ps(pair(b[2], b[6]), pair(a[2], a[6]));
    const __m256 d3 = _mm256_sub_ps(pair(b[3], b[7]), pair(a[3], a[7]));
    const __m256 q0 = _mm256_mul_ps(d0, d0), q1 = _mm256_mul_ps(d1, d1);
    const __m256 q2 = _mm256_mul_ps(d2, d2), q3 = _mm256_mul_ps(d3, d3);
    // The 4x4 transpose in each half: dx^2, dy^2, dz^2 of springs 0-3 | 4-7.
    const __m256 t0 = _mm256_unpacklo_ps(q0, q1), t1 = _mm256_unpacklo_ps(q2, q3);
    const __m256 t2 = _mm256_unpackhi_ps(q0, q1), t3 = _mm256_unpackhi_ps(q2, q3);
    const __m256 xx = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    const __m256 yy = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 zz = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    const __m256 len = _mm256_sqrt_ps(_mm256_add_ps(_mm256_add_ps(xx, yy), zz));
    // overPositive() eight wide: c = 0 where |d| = 0, with no division by zero.
    const __m256 ok = _mm256_cmp_ps(len, _mm256_setzero_ps(), _CMP_GT_OQ);
    const __m256 den =
        _mm256_or_ps(_mm256_and_ps(ok, len), _mm256_andnot_ps(ok, _mm256_set1_ps(1.0f)));
    const __m256 stretch =
        _mm256_mul_ps(_mm256_loadu_ps(K + s), _mm256_sub_ps(len, _mm256_loadu_ps(L0 + s)));
    const __m256 cc = _mm256_and_ps(ok, _mm256_div_ps(stretch, den));
    const __m256 cd0 = _mm256_mul_ps(_mm256_shuffle_ps(cc, cc, 0x00), d0);
    const __m256 cd1 = _mm256_mul_ps(_mm256_shuffle_ps(cc, cc, 0x55), d1);
    const __m256 cd2 = _mm256_mul_ps(_mm256_shuffle_ps(cc, cc, 0xAA), d2);
    const __m256 cd3 = _mm256_mul_ps(_mm256_shuffle_ps(cc, cc, 0xFF), d3);
    apply(a[0], b[0], F4{_mm256_castps256_ps128(cd0)});
    apply(a[1], b[1], F4{_mm256_castps256_ps128(cd1)});
    apply(a[2], b[2], F4{_mm256_castps256_ps128(cd2)});
    apply(a[3], b[3], F4{_mm256_castps256_ps128(cd3)});
    apply(a[4], b[4], F4{_mm256_extractf128_ps(cd0, 1)});
    apply(a[5], b[5], F4{_mm256_extractf128_ps(cd1, 1)});
    apply(a[6], b[6], F4{_mm256_extractf128_ps(cd2, 1)});
    apply(a[7], b[7], F4{_mm256_extractf128_ps(cd3, 1)});
  }
#else
  for (size_t s = c.s; s < end; s += 4) {
    const uint32_t* a = A + s;
    const uint32_t* b = B + s;
    const F4 d0 = load4(X + b[0]) - load4(X + a[0]);
    const F4 d1 = load4(X + b[1]) - load4(X + a[1]);
    const F4 d2 = load4(X + b[2]) - load4(X + a[2]);
    const F4 d3 = load4(X + b[3]) - load4(X + a[3]);
    F4 q0 = d0 * d0, q1 = d1 * d1, q2 = d2 * d2, q3 = d3 * d3;
    transpose(q0, q1, q2, q3);  // q0 = the four dx^2, q1 = dy^2, q2 = dz^2
    // The same expression (and rounding) as length3(), so a spring at rest gives exactly 0.
    const F4 len = sqrt4((q0 + q1) + q2);
    const F4 cc = overPositive(load4(K + s) * (len - load4(L0 + s)), len);
    apply(a[0], b[0], lane<0>(cc) * d0);
    apply(a[1], b[1], lane<1>(cc) * d1);
    apply(a[2], b[2], lane<2>(cc) * d2);
    apply(a[3], b[3], lane<3>(cc) * d3);
  }
#endif
  if (end < w.springs) {
    const uint32_t ready = A[end];  // vertices below it (offset ready / 4) are complete
    if (cur < ready) {
      flush();
      cur = ready;
      run = splat(0.0f);
    }
    const size_t whole = size_t(ready / 4) & ~size_t(3);
    if (whole > c.done) {
      integrate(c.done, whole);
      c.done = whole;
    }
    c.s = end;
  } else {
    if (w.springs) flush();
    integrate(c.done, w.vertices);
    c.done = w.vertices;
    c.s = Cursor::kFinished;
  }
  c.cur = cur;
  store4(c.run, run);
}

// One chunk, after the step's pass where it is due (see Sweep::pass).
[[gnu::always_inline]] inline void passAndSweepChunk(const Sweep& w, Cursor& c) {
  if (w.pass && c.s == w.passChunk * kChunk) w.pass(w.passData, w.x, w.f);
  sweepChunk(w, c);
}

// See StepsFunction.
void sweepSteps(const Sweep& w, int steps) {
  Cursor c[kMaxFused];
  for (int t = 0; t < steps; ++t) c[t] = Cursor::start(w);
  // Whether step t may sweep its next chunk behind step t - 1.
  const auto behind = [&](int t) __attribute__((always_inline)) {
    const Cursor& ahead = c[t - 1];
    if (ahead.finished()) return true;
    const size_t chunk = c[t].s / kChunk;
    return w.reach[chunk] < ahead.done &&
           (!w.pass || chunk != w.passChunk || ahead.done >= w.passNeeds);
  };
  while (!c[steps - 1].finished()) {
    if (!c[0].finished()) passAndSweepChunk(w, c[0]);
    for (int t = 1; t < steps; ++t) {
      while (!c[t].finished() && behind(t)) passAndSweepChunk(w, c[t]);
    }
  }
}

void sweepOneChunk(const Sweep& w, Cursor& c) {
  passAndSweepChunk(w, c);
}

Kernel thisKernel() {
  return {sweepOneChunk, sweepSteps};
}
