#include "mimic/sim/spring_solver.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace mimic {

namespace {

bool finitePositive(float x) {
  return std::isfinite(x) && x > 0.0f;
}

// One function for the spring length, so rest lengths and step lengths round identically and
// a mesh at rest feels exactly zero force.
inline float length3(float dx, float dy, float dz) {
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Undirected edges bucketed by their smaller vertex (a counting sort: O(N) for meshes of
// bounded degree), each with the vertices opposite it in its (at most two) triangles.
struct EdgeTable {
  std::vector<uint32_t> start;  // CSR offsets by smaller vertex
  std::vector<uint32_t> other;  // larger vertex
  std::vector<uint32_t> opp0, opp1;
  std::vector<uint8_t> uses;
};

constexpr uint32_t kNone = 0xffffffffu;

EdgeTable buildEdges(size_t nv, const std::vector<std::array<uint32_t, 3>>& tris) {
  EdgeTable t;
  t.start.assign(nv + 1, 0);
  for (const auto& f : tris)
    for (int k = 0; k < 3; ++k) ++t.start[std::min(f[k], f[(k + 1) % 3]) + 1];
  for (size_t i = 0; i < nv; ++i) t.start[i + 1] += t.start[i];
  const size_t slots = t.start[nv];
  t.other.assign(slots, kNone);
  t.opp0.assign(slots, kNone);
  t.opp1.assign(slots, kNone);
  t.uses.assign(slots, 0);
  for (const auto& f : tris) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = std::min(f[k], f[(k + 1) % 3]), b = std::max(f[k], f[(k + 1) % 3]);
      const uint32_t opposite = f[(k + 2) % 3];
      // Find b in a's bucket (buckets are as short as a vertex's degree) or take a free slot.
      for (uint32_t s = t.start[a]; s < t.start[a + 1]; ++s) {
        if (t.other[s] == b || t.other[s] == kNone) {
          t.other[s] = b;
          (t.uses[s] == 0 ? t.opp0[s] : t.opp1[s]) = opposite;
          t.uses[s] = uint8_t(std::min(255, t.uses[s] + 1));
          break;
        }
      }
    }
  }
  return t;
}

// Breadth-first order from vertex 0 (and each further component): neighbouring vertices get
// nearby indices whatever order the file had, which keeps the spring loop in cache.
std::vector<uint32_t> breadthFirstOrder(size_t nv, const EdgeTable& e) {
  std::vector<uint32_t> degree(nv + 1, 0);
  for (size_t a = 0; a < nv; ++a)
    for (uint32_t s = e.start[a]; s < e.start[a + 1]; ++s)
      if (e.other[s] != kNone) {
        ++degree[a + 1];
        ++degree[e.other[s] + 1];
      }
  for (size_t i = 0; i < nv; ++i) degree[i + 1] += degree[i];
  std::vector<uint32_t> adj(degree[nv]), fill(degree.begin(), degree.end() - 1);
  for (size_t a = 0; a < nv; ++a)
    for (uint32_t s = e.start[a]; s < e.start[a + 1]; ++s)
      if (uint32_t b = e.other[s]; b != kNone) {
        adj[fill[a]++] = b;
        adj[fill[b]++] = uint32_t(a);
      }
  std::vector<uint32_t> order;
  order.reserve(nv);
  std::vector<uint8_t> seen(nv, 0);
  for (size_t root = 0; root < nv; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    size_t head = order.size();
    order.push_back(uint32_t(root));
    while (head < order.size()) {
      const uint32_t v = order[head++];
      for (uint32_t k = degree[v]; k < degree[v + 1]; ++k)
        if (!seen[adj[k]]) {
          seen[adj[k]] = 1;
          order.push_back(adj[k]);
        }
    }
  }
  return order;
}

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

// Springs go through the kernel four at a time (the model is padded to whole groups); every
// kChunk springs the vertices whose forces are complete are integrated.
constexpr size_t kGroup = 4, kChunk = 64;

// Everything one step reads and writes.
struct Sweep {
  float* x;  // positions, 4 floats per vertex
  float* v;  // velocities
  float* f;  // spring forces gathered so far this step (zero between steps)
  const float *ext, *rest, *normal, *decay, *dtInvMass;
  const uint32_t *a, *b;  // springs, sorted by a < b, padded to kGroup
  const float *k, *len0;
  size_t vertices, springs;
  float kr, kn, dt;
};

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
[[gnu::always_inline]] inline void sweepBody(const Sweep& w) {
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
    for (size_t i = from; i < to; ++i) {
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
  size_t done = 0;
  uint32_t cur = w.springs ? A[0] : 0;
  F4 run = splat(0.0f);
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
  for (size_t s = 0; s < w.springs; s += kGroup) {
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
    const F4 c = overPositive(load4(K + s) * (len - load4(L0 + s)), len);
    apply(a[0], b[0], lane<0>(c) * d0);
    apply(a[1], b[1], lane<1>(c) * d1);
    apply(a[2], b[2], lane<2>(c) * d2);
    apply(a[3], b[3], lane<3>(c) * d3);
    const size_t next = s + kGroup;
    if (next % kChunk == 0 && next < w.springs) {
      const size_t ready = A[next];  // vertices below it are complete
      if (cur < ready) {
        flush();
        cur = uint32_t(ready);
        run = splat(0.0f);
      }
      integrate(done, ready);
      done = std::max(done, ready);
    }
  }
  if (w.springs) flush();
  integrate(done, w.vertices);
}

void sweepPortable(const Sweep& w) {
  sweepBody(w);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// The same instructions in their AVX (VEX) encoding: fewer register copies, the same IEEE
// operations and so the same bits. No FMA (it would round differently).
__attribute__((target("avx2"))) void sweepAvx2(const Sweep& w) {
  sweepBody(w);
}
using SweepKernel = void (*)(const Sweep&);
SweepKernel pickSweepKernel() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") ? sweepAvx2 : sweepPortable;
}
#else
using SweepKernel = void (*)(const Sweep&);
SweepKernel pickSweepKernel() {
  return sweepPortable;
}
#endif

}  // namespace

Status SpringModelOptions::validate(size_t vertexCount) const {
  if (!std::isfinite(edgeStiffness) || edgeStiffness < 0 || edgeStiffness > 1e9f)
    return Error{"edge stiffness must be in [0, 1e9]"};
  if (!std::isfinite(bendStiffness) || bendStiffness < 0 || bendStiffness > 1e9f)
    return Error{"bending stiffness must be in [0, 1e9]"};
  if (!finitePositive(vertexMass) || vertexMass < 1e-6f || vertexMass > 1e6f)
    return Error{"vertex mass must be in [1e-6, 1e6] g"};
  if (!stiffnessScale.empty() && stiffnessScale.size() != vertexCount)
    return Error{"stiffness scale has " + std::to_string(stiffnessScale.size()) + " values for " +
                 std::to_string(vertexCount) + " vertices"};
  for (float s : stiffnessScale)
    if (!std::isfinite(s) || s < 0 || s > 1e3f)
      return Error{"stiffness scales must be in [0, 1000]"};
  return {};
}

Expected<SpringModel> buildSpringModel(const TriMesh& mesh, const SpringModelOptions& o) {
  MeshCheckOptions check;
  check.requireManifold = false;
  if (Status st = checkMesh(mesh, check); !st) return st.error();
  if (Status st = o.validate(mesh.vertexCount()); !st) return st.error();
  const size_t nv = mesh.vertexCount();
  const EdgeTable edges = buildEdges(nv, mesh.triangles);

  SpringModel m;
  m.order = breadthFirstOrder(nv, edges);
  m.inverse.resize(nv);
  for (size_t i = 0; i < nv; ++i) m.inverse[m.order[i]] = uint32_t(i);
  m.restX.resize(nv);
  m.restY.resize(nv);
  m.restZ.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& p = mesh.positions[m.order[i]];
    m.restX[i] = p.x;
    m.restY[i] = p.y;
    m.restZ[i] = p.z;
  }
  m.mass.assign(nv, o.vertexMass);
  const std::vector<glm::vec3> normals = mesh.normals.size() == nv
                                             ? mesh.normals
                                             : computeVertexNormals(mesh.positions, mesh.triangles);
  m.normal.resize(3 * nv);
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& n = normals[m.order[i]];
    const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    const float inv = len > 0.0f && std::isfinite(len) ? 1.0f / len : 0.0f;
    for (int c = 0; c < 3; ++c) m.normal[3 * i + size_t(c)] = n[c] * inv;
  }

  const auto scale = [&](uint32_t meshVertex) {
    return o.stiffnessScale.empty() ? 1.0f : o.stiffnessScale[meshVertex];
  };
  struct Raw {
    uint32_t a, b;
    float k, base;  // scaled stiffness, and what it would be without the scale
  };
  std::vector<Raw> raw;
  raw.reserve(edges.other.size() * 2);
  const auto add = [&](uint32_t u, uint32_t v, float k) {
    const float kk = k * 0.5f * (scale(u) + scale(v));
    uint32_t a = m.inverse[u], b = m.inverse[v];
    if (a > b) std::swap(a, b);
    raw.push_back({a, b, kk, k});
  };
  for (size_t a = 0; a < nv; ++a) {
    for (uint32_t s = edges.start[a]; s < edges.start[a + 1]; ++s) {
      if (edges.other[s] == kNone) continue;
      add(uint32_t(a), edges.other[s], o.edgeStiffness);
      if (edges.uses[s] == 2 && edges.opp0[s] != edges.opp1[s])
        add(edges.opp0[s], edges.opp1[s], o.bendStiffness);
    }
  }
  // Mass scaling: a node whose springs are stiffer than the uniform skin's gets that much more
  // mass, so its natural frequency (and the global stable step, set by the stiffest node)
  // stays that of the uniform skin. Equilibria do not depend on the masses.
  if (o.scaleMassWithStiffness && !o.stiffnessScale.empty()) {
    std::vector<double> scaled(nv, 0.0), base(nv, 0.0);
    for (const Raw& r : raw) {
      scaled[r.a] += r.k;
      scaled[r.b] += r.k;
      base[r.a] += r.base;
      base[r.b] += r.base;
    }
    for (size_t i = 0; i < nv; ++i)
      if (base[i] > 0.0 && scaled[i] > base[i])
        m.mass[i] = float(o.vertexMass * scaled[i] / base[i]);
  }
  // Counting sort by the first endpoint so the spring loop walks memory forward.
  std::vector<uint32_t> count(nv + 1, 0);
  for (const Raw& r : raw) ++count[r.a + 1];
  for (size_t i = 0; i < nv; ++i) count[i + 1] += count[i];
  const size_t ns = raw.size();
  m.springA.resize(ns);
  m.springB.resize(ns);
  m.stiffness.resize(ns);
  m.restLength.resize(ns);
  for (const Raw& r : raw) {
    const uint32_t s = count[r.a]++;
    m.springA[s] = r.a;
    m.springB[s] = r.b;
    m.stiffness[s] = r.k;
    m.restLength[s] = length3(m.restX[r.b] - m.restX[r.a], m.restY[r.b] - m.restY[r.a],
                              m.restZ[r.b] - m.restZ[r.a]);
  }
  return m;
}

Status SpringSolverOptions::validate() const {
  if (!std::isfinite(damping) || damping < 0 || damping > 1e9f)
    return Error{"damping must be in [0, 1e9]"};
  if (!std::isfinite(restStiffness) || restStiffness < 0 || restStiffness > 1e9f)
    return Error{"rest stiffness must be in [0, 1e9]"};
  if (!std::isfinite(restNormalStiffness) || restNormalStiffness < 0 || restNormalStiffness > 1e9f)
    return Error{"rest normal stiffness must be in [0, 1e9]"};
  if (!std::isfinite(safety) || safety <= 0 || safety > 1) return Error{"safety must be in (0, 1]"};
  if (maxSubsteps < 1 || maxSubsteps > 10000000) return Error{"max substeps must be in [1, 1e7]"};
  return {};
}

SpringSolver::SpringSolver(SpringModel model, const SpringSolverOptions& options)
    : model_(std::move(model)), options_(options) {
  assert(options_.validate().ok());
  const size_t n = model_.vertexCount();
  rest_.assign(4 * n, 0.0f);
  normal_.assign(4 * n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    rest_[4 * i] = model_.restX[i];
    rest_[4 * i + 1] = model_.restY[i];
    rest_[4 * i + 2] = model_.restZ[i];
    if (model_.normal.size() == 3 * n)
      for (int c = 0; c < 3; ++c) normal_[4 * i + size_t(c)] = model_.normal[3 * i + size_t(c)];
  }
  pos_ = rest_;
  for (auto* v : {&vel_, &force_, &external_}) v->assign(4 * n, 0.0f);
  invMass_.resize(n);
  for (size_t i = 0; i < n; ++i) invMass_[i] = 1.0f / model_.mass[i];
  buildSweep();
  computeStableStep();
}

void SpringSolver::buildSweep() {
  // The sweep needs every spring as (smaller, larger) end, sorted by the smaller end (a stable
  // counting sort keeps the model's order among a vertex's springs), and padded to whole groups.
  const size_t n = model_.vertexCount(), ns = model_.springCount();
  std::vector<uint32_t> count(n + 1, 0);
  for (size_t s = 0; s < ns; ++s) ++count[std::min(model_.springA[s], model_.springB[s]) + 1];
  for (size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  const size_t padded = (ns + kGroup - 1) / kGroup * kGroup;
  const uint32_t last = n > 0 ? uint32_t(n - 1) : 0;
  sweepA_.assign(padded, last);  // padding: a zero-length spring of stiffness 0 on the last
  sweepB_.assign(padded, last);  // vertex, which adds exactly zero
  sweepK_.assign(padded, 0.0f);
  sweepL_.assign(padded, 0.0f);
  for (size_t s = 0; s < ns; ++s) {
    const uint32_t a = model_.springA[s], b = model_.springB[s];
    const uint32_t t = count[std::min(a, b)]++;
    sweepA_[t] = std::min(a, b);
    sweepB_[t] = std::max(a, b);
    sweepK_[t] = model_.stiffness[s];
    sweepL_[t] = model_.restLength[s];
  }
}

Expected<SpringSolver> SpringSolver::create(SpringModel model, const SpringSolverOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  return SpringSolver(std::move(model), options);
}

void SpringSolver::computeStableStep() {
  // Gershgorin: every eigenvalue of M^-1 K is at most max_i (2 sum_j k_ij + k_r) / m_i.
  std::vector<double> ksum(model_.vertexCount(), 0.0);
  for (size_t s = 0; s < model_.springCount(); ++s) {
    ksum[model_.springA[s]] += model_.stiffness[s];
    ksum[model_.springB[s]] += model_.stiffness[s];
  }
  double lambda = 0.0;
  for (size_t i = 0; i < ksum.size(); ++i)
    lambda =
        std::max(lambda, (2.0 * ksum[i] + options_.restStiffness + options_.restNormalStiffness) /
                             model_.mass[i]);
  stableDt_ = lambda > 0.0 ? float(options_.safety * 2.0 / std::sqrt(lambda)) : 1.0f;
}

Status SpringSolver::setExternalForces(const std::vector<glm::vec3>& forces) {
  const size_t n = model_.vertexCount();
  if (forces.empty()) {
    std::fill(external_.begin(), external_.end(), 0.0f);
    return {};
  }
  if (forces.size() != n)
    return Error{"external forces have " + std::to_string(forces.size()) + " entries for " +
                 std::to_string(n) + " vertices"};
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3& f = forces[model_.order[i]];
    if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
      return Error{"external force on vertex " + std::to_string(model_.order[i]) +
                   " is not finite"};
  }
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3& f = forces[model_.order[i]];
    external_[4 * i] = f.x;
    external_[4 * i + 1] = f.y;
    external_[4 * i + 2] = f.z;
  }
  return {};
}

void SpringSolver::step(float dt) {
  const size_t n = model_.vertexCount();
  if (n == 0) return;
  // exp() per vertex per substep would cost as much as the springs: cache it per dt.
  if (dt != decayDt_) {
    decay_.resize(n);
    dtInvMass_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      decay_[i] = std::exp(-options_.damping * dt * invMass_[i]);
      dtInvMass_[i] = dt * invMass_[i];
    }
    decayDt_ = dt;
  }
  Sweep w;
  w.x = pos_.data();
  w.v = vel_.data();
  w.f = force_.data();
  w.ext = external_.data();
  w.rest = rest_.data();
  w.normal = normal_.data();
  w.decay = decay_.data();
  w.dtInvMass = dtInvMass_.data();
  w.a = sweepA_.data();
  w.b = sweepB_.data();
  w.k = sweepK_.data();
  w.len0 = sweepL_.data();
  w.vertices = n;
  w.springs = sweepA_.size();
  w.kr = options_.restStiffness;
  w.kn = options_.restNormalStiffness;
  w.dt = dt;
  static const SweepKernel kernel = pickSweepKernel();
  kernel(w);
}

StepSummary SpringSolver::advance(float frameTime) {
  StepSummary summary;
  if (!(frameTime > 0.0f) || !std::isfinite(frameTime)) return summary;
  const double wanted = std::ceil(double(frameTime) / double(stableDt_));
  int steps = int(std::min<double>(wanted, options_.maxSubsteps));
  summary.clamped = wanted > options_.maxSubsteps;
  summary.substep = summary.clamped ? stableDt_ : frameTime / float(steps);
  for (int s = 0; s < steps; ++s) step(summary.substep);
  summary.substeps = steps;
  summary.kineticEnergy = kineticEnergy();
  return summary;
}

void SpringSolver::resetToRest() {
  pos_ = rest_;
  std::fill(vel_.begin(), vel_.end(), 0.0f);
}

SpringState SpringSolver::state() const {
  // x, y, z per vertex (the kernel's fourth lane is always 0 and stays inside).
  const size_t n = model_.vertexCount();
  SpringState s;
  s.position.resize(3 * n);
  s.velocity.resize(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) {
      s.position[3 * i + c] = pos_[4 * i + c];
      s.velocity[3 * i + c] = vel_[4 * i + c];
    }
  return s;
}

Status SpringSolver::setState(const SpringState& state) {
  const size_t n = model_.vertexCount();
  if (state.position.size() != 3 * n || state.velocity.size() != 3 * n)
    return Error{"solver state of " + std::to_string(state.position.size() / 3) +
                 " vertices for a model of " + std::to_string(n)};
  const auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!finite(state.position) || !finite(state.velocity))
    return Error{"solver state has non-finite values"};
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) {
      pos_[4 * i + c] = state.position[3 * i + c];
      vel_[4 * i + c] = state.velocity[3 * i + c];
    }
  return {};
}

std::vector<glm::vec3> SpringSolver::positions() const {
  std::vector<glm::vec3> out(model_.vertexCount());
  for (size_t i = 0; i < out.size(); ++i)
    out[model_.order[i]] = {pos_[4 * i], pos_[4 * i + 1], pos_[4 * i + 2]};
  return out;
}

Status SpringSolver::setPositions(const std::vector<glm::vec3>& p) {
  if (p.size() != model_.vertexCount())
    return Error{"got " + std::to_string(p.size()) + " positions for " +
                 std::to_string(model_.vertexCount()) + " vertices"};
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::vec3& q = p[model_.order[i]];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      return Error{"position of vertex " + std::to_string(model_.order[i]) + " is not finite"};
  }
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::vec3& q = p[model_.order[i]];
    pos_[4 * i] = q.x;
    pos_[4 * i + 1] = q.y;
    pos_[4 * i + 2] = q.z;
  }
  return {};
}

double SpringSolver::kineticEnergy() const {
  double e = 0.0;
  for (size_t i = 0; i < model_.vertexCount(); ++i)
    for (size_t c = 0; c < 3; ++c)
      e += 0.5 * model_.mass[i] * double(vel_[4 * i + c]) * vel_[4 * i + c];
  return e;
}

double SpringSolver::maxSpeed() const {
  double v2 = 0.0;
  for (size_t i = 0; i + 3 < vel_.size(); i += 4)
    v2 = std::max(v2, double(vel_[i]) * vel_[i] + double(vel_[i + 1]) * vel_[i + 1] +
                          double(vel_[i + 2]) * vel_[i + 2]);
  return std::sqrt(v2);
}

double SpringSolver::springEnergy() const {
  double e = 0.0;
  for (size_t s = 0; s < model_.springCount(); ++s) {
    const float* a = &pos_[4 * model_.springA[s]];
    const float* b = &pos_[4 * model_.springB[s]];
    const double d = length3(b[0] - a[0], b[1] - a[1], b[2] - a[2]) - model_.restLength[s];
    e += 0.5 * model_.stiffness[s] * d * d;
  }
  for (size_t i = 0; i + 3 < pos_.size(); i += 4) {
    double along = 0.0;
    for (size_t c = 0; c < 3; ++c) {
      const double d = pos_[i + c] - rest_[i + c];
      e += 0.5 * options_.restStiffness * d * d;
      along += double(normal_[i + c]) * d;
    }
    e += 0.5 * options_.restNormalStiffness * along * along;
  }
  return e;
}

}  // namespace mimic
