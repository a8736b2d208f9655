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
// Per spring: d = P_b - P_a, c = k (|d| - l0) / |d| (0 for |d| = 0), F_a += c d, F_b -= c d.
// A vertex's springs as the smaller end are consecutive, so their sum is kept in a register
// (`run`) and added once; the other ends are scattered. Per vertex, symplectic Euler:
// F = (F_ext + k_r (P0 - P) + k_n n n.(P0 - P)) + F_springs, v = (v + dt F / m) exp(-h dt / m),
// P += dt v, and the spring force is cleared for the next step.
//
// sweepChunk() moves one step's cursor over one chunk of springs and integrates the vertices
// that chunk completes.
[[gnu::always_inline]] inline void sweepChunk(const Sweep& w, Cursor& c) {
  // Local restrict pointers: through the struct, every store would force the pointers to be
  // reloaded.
  float* __restrict X = w.x;
  float* __restrict V = w.v;
  float* __restrict F = w.f;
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
      const __m512 force = _mm512_add_ps(feedback, _mm512_loadu_ps(F + j));
      const __m512 v = _mm512_mul_ps(
          _mm512_add_ps(_mm512_loadu_ps(V + j), _mm512_mul_ps(spread(dtm + i), force)),
          spread(decay + i));
      _mm512_storeu_ps(V + j, v);
      _mm512_storeu_ps(X + j, _mm512_add_ps(x, _mm512_mul_ps(dt16, v)));
      _mm512_storeu_ps(F + j, _mm512_setzero_ps());
    }
#endif
    for (; i < to; ++i) {
      const size_t j = 4 * i;
      const F4 x = load4(X + j), n = load4(nrm + j);
      const F4 d = load4(rest + j) - x;
      const F4 feedback = (load4(ext + j) + kr * d) + splat(kn * dot3(n, d)) * n;
      const F4 v = (load4(V + j) + splat(dtm[i]) * (feedback + load4(F + j))) * splat(decay[i]);
      store4(V + j, v);
      store4(X + j, x + dt * v);
      store4(F + j, splat(0.0f));
    }
  };
  uint32_t cur = c.cur;
  F4 run = load4(c.run);
  const auto flush = [&]() __attribute__((always_inline)) {
    store4(F + 4 * cur, load4(F + 4 * cur) + run);
  };
  const auto apply = [&](uint32_t i, uint32_t j, F4 cd) __attribute__((always_inline)) {
    if (i != cur) {
      flush();
      cur = i;
      run = cd;
    } else {
      run = run + cd;
    }
    store4(F + 4 * j, load4(F + 4 * j) - cd);
  };
  const size_t end = std::min(c.s + kChunk, w.springs);
  for (size_t s = c.s; s < end; s += kGroup) {
    const uint32_t* a = A + s;
    const uint32_t* b = B + s;
    const F4 d0 = load4(X + 4 * b[0]) - load4(X + 4 * a[0]);
    const F4 d1 = load4(X + 4 * b[1]) - load4(X + 4 * a[1]);
    const F4 d2 = load4(X + 4 * b[2]) - load4(X + 4 * a[2]);
    const F4 d3 = load4(X + 4 * b[3]) - load4(X + 4 * a[3]);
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
  if (end < w.springs) {
    const size_t ready = A[end];  // vertices below it are complete
    if (cur < ready) {
      flush();
      cur = uint32_t(ready);
      run = splat(0.0f);
    }
    integrate(c.done, ready);
    c.done = std::max(c.done, ready);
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

// See StepsFunction.
void sweepSteps(const Sweep& w, int steps) {
  Cursor c[kMaxFused];
  for (int t = 0; t < steps; ++t) c[t] = Cursor::start(w);
  while (!c[steps - 1].finished()) {
    if (!c[0].finished()) sweepChunk(w, c[0]);
    for (int t = 1; t < steps; ++t) {
      while (!c[t].finished() && (c[t - 1].finished() || w.reach[c[t].s / kChunk] < c[t - 1].done))
        sweepChunk(w, c[t]);
    }
  }
}

void sweepOneChunk(const Sweep& w, Cursor& c) {
  sweepChunk(w, c);
}

Kernel thisKernel() {
  return {sweepOneChunk, sweepSteps};
}
