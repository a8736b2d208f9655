#include "spring_hinges.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace mimic::hinges {

namespace {

constexpr float kPi = 3.14159265358979f;

struct V3 {
  float x, y, z;
};
inline V3 load(const float* p) {
  return {p[0], p[1], p[2]};
}
inline V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V3 operator*(float s, V3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline float dot(V3 a, V3 b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// The hinge's frame: the edge and the wings' (unnormalised) normals.
struct Frame {
  V3 e, nA, nB;
  float e2, nA2, nB2;
};
inline Frame frameOf(V3 x0, V3 x1, V3 a, V3 b) {
  Frame f;
  f.e = x1 - x0;
  f.nA = cross(f.e, a - x0);
  f.nB = cross(b - x0, f.e);
  f.e2 = dot(f.e, f.e);
  f.nA2 = dot(f.nA, f.nA);
  f.nB2 = dot(f.nB, f.nB);
  return f;
}
inline float angleOf(const Frame& f) {
  const float len = std::sqrt(f.e2);
  const float s = len > 0.0f ? dot(cross(f.nA, f.nB), f.e) / len : 0.0f;
  return std::atan2(s, dot(f.nA, f.nB));
}
// theta - theta0 in (-pi, pi]: a crease folded past the opposite side is the nearer angle.
inline float deviation(float theta, float rest) {
  float d = theta - rest;
  if (d > kPi) d -= 2.0f * kPi;
  if (d <= -kPi) d += 2.0f * kPi;
  return d;
}

// A wing's weight s(t) = t^2 (3 - 2t), t = |n|^2 / fade clamped to [0, 1]: 1 down to the fade,
// then smoothly to 0 as the triangle collapses. Kept as s / |n|^2 and ds / d|n|^2, which stay
// finite at |n| = 0 (s / |n|^2 = t (3 - 2t) / fade), so a collapsed wing divides by nothing.
struct Wing {
  float s, sOverN2, dsdN2;
};
inline Wing wingOf(float n2, float fade) {
  if (n2 >= fade) return {1.0f, 1.0f / n2, 0.0f};
  const float t = n2 / fade;
  return {t * t * (3.0f - 2.0f * t), t * (3.0f - 2.0f * t) / fade, 6.0f * t * (1.0f - t) / fade};
}

// The gradient of E / k = 1/2 sA sB d^2 at the four corners (e0, e1, a, b), d = theta - theta0:
//   d T + 1/2 d^2 W,  T = sA sB dtheta/dx,  W = sB dsA/dx + sA dsB/dx.
struct Gradient {
  V3 g0, g1, gA, gB;
};
// T, with dtheta/da = -|e| nA / |nA|^2 (and b likewise), dtheta/dx1 = -pA dtheta/da - pB
// dtheta/db, pA = (a - x0).e / |e|^2, and x0's part minus the others' (translation).
inline Gradient thetaPart(const Frame& f, V3 x0, V3 a, V3 b, Wing wa, Wing wb) {
  const float len = std::sqrt(f.e2);
  Gradient t;
  t.gA = (-len * wb.s * wa.sOverN2) * f.nA;
  t.gB = (-len * wa.s * wb.sOverN2) * f.nB;
  const float inv = f.e2 > 0.0f ? 1.0f / f.e2 : 0.0f;
  const float pA = dot(a - x0, f.e) * inv, pB = dot(b - x0, f.e) * inv;
  t.g1 = (-pA) * t.gA + (-pB) * t.gB;
  t.g0 = -1.0f * (t.gA + t.gB + t.g1);
  return t;
}
// W, with d|nA|^2/da = 2 nA x e, d|nA|^2/dx1 = 2 (a - x0) x nA, d|nB|^2/db = 2 e x nB,
// d|nB|^2/dx1 = 2 nB x (b - x0). Zero unless a wing is below its fade.
inline Gradient weightPart(const Frame& f, V3 x0, V3 a, V3 b, Wing wa, Wing wb) {
  const float cA = 2.0f * wb.s * wa.dsdN2, cB = 2.0f * wa.s * wb.dsdN2;
  Gradient w;
  w.gA = cA * cross(f.nA, f.e);
  w.gB = cB * cross(f.e, f.nB);
  w.g1 = cA * cross(a - x0, f.nA) + cB * cross(f.nB, b - x0);
  w.g0 = -1.0f * (w.gA + w.gB + w.g1);
  return w;
}
inline Gradient gradientOf(const Frame& f, V3 x0, V3 a, V3 b, float d, Wing wa, Wing wb) {
  const Gradient t = thetaPart(f, x0, a, b, wa, wb);
  if (wa.dsdN2 == 0.0f && wb.dsdN2 == 0.0f) return {d * t.g0, d * t.g1, d * t.gA, d * t.gB};
  const Gradient w = weightPart(f, x0, a, b, wa, wb);
  const float h = 0.5f * d * d;
  return {d * t.g0 + h * w.g0, d * t.g1 + h * w.g1, d * t.gA + h * w.gA, d * t.gB + h * w.gB};
}

inline void addTo(float* g, V3 v) {
  g[0] += v.x;
  g[1] += v.y;
  g[2] += v.z;
}

}  // namespace

Expected<std::vector<std::array<uint32_t, 4>>> orientHinges(
    const TriMesh& mesh, const std::vector<std::array<uint32_t, 2>>& edges) {
  const uint32_t nv = uint32_t(mesh.vertexCount());
  constexpr uint32_t kNone = 0xffffffffu;
  // Edges sorted by their smaller end, so each triangle edge finds its hinge by binary search.
  std::vector<std::array<uint32_t, 3>> keyed(edges.size());  // min, max, hinge
  for (size_t h = 0; h < edges.size(); ++h) {
    const auto [u, v] = edges[h];
    if (u >= nv || v >= nv || u == v)
      return Error{"hinge edge (" + std::to_string(u) + ", " + std::to_string(v) +
                   ") is not an edge of a mesh of " + std::to_string(nv) + " vertices"};
    keyed[h] = {std::min(u, v), std::max(u, v), uint32_t(h)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::array<uint32_t, 4>> out(edges.size(), {kNone, kNone, kNone, kNone});
  std::vector<uint8_t> count(edges.size(), 0), twice(edges.size(), 0);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t p = t[k], q = t[(k + 1) % 3], w = t[(k + 2) % 3];
      const std::array<uint32_t, 3> key{std::min(p, q), std::max(p, q), 0};
      auto it = std::lower_bound(keyed.begin(), keyed.end(), key);
      for (; it != keyed.end() && (*it)[0] == key[0] && (*it)[1] == key[1]; ++it) {
        const uint32_t h = (*it)[2];
        uint32_t& wing = p == edges[h][0] ? out[h][2] : out[h][3];  // runs u -> v, or v -> u
        if (wing != kNone) twice[h] = 1;  // two triangles the same way round
        wing = w;
        count[h] = uint8_t(std::min(255, count[h] + 1));
      }
    }
  }
  for (size_t h = 0; h < edges.size(); ++h) {
    if (count[h] != 2 || twice[h])
      return Error{"hinge edge (" + std::to_string(edges[h][0]) + ", " +
                   std::to_string(edges[h][1]) +
                   ") is not shared by exactly two consistently oriented triangles"};
    out[h][0] = edges[h][0];
    out[h][1] = edges[h][1];
  }
  return out;
}

float dihedralAngle(const float* x0, const float* x1, const float* a, const float* b) {
  return angleOf(frameOf(load(x0), load(x1), load(a), load(b)));
}

std::array<float, 2> wingAreas2(const float* x0, const float* x1, const float* a, const float* b) {
  const Frame f = frameOf(load(x0), load(x1), load(a), load(b));
  return {f.nA2, f.nB2};
}

void addMinusForces(const HingeView& h, const float* x, float* g) {
  for (size_t i = 0; i < h.count; ++i) {
    const uint32_t* e = h.ends + 4 * i;
    const V3 x0 = load(x + e[0]), x1 = load(x + e[1]), a = load(x + e[2]), b = load(x + e[3]);
    const Frame f = frameOf(x0, x1, a, b);
    const float d = deviation(angleOf(f), h.rest[i]);
    if (d == 0.0f) continue;  // at rest exactly: nothing to add (and no -0 to add)
    const Gradient q =
        gradientOf(f, x0, a, b, d, wingOf(f.nA2, h.fade[2 * i]), wingOf(f.nB2, h.fade[2 * i + 1]));
    addTo(g + e[0], h.k[i] * q.g0);
    addTo(g + e[1], h.k[i] * q.g1);
    addTo(g + e[2], h.k[i] * q.gA);
    addTo(g + e[3], h.k[i] * q.gB);
  }
}

void sweepPass(const void* data, const float* x, float* g) {
  addMinusForces(*static_cast<const HingeView*>(data), x, g);
}

double energy(const HingeView& h, const float* x) {
  double e = 0.0;
  for (size_t i = 0; i < h.count; ++i) {
    const uint32_t* c = h.ends + 4 * i;
    const Frame f = frameOf(load(x + c[0]), load(x + c[1]), load(x + c[2]), load(x + c[3]));
    const double d = deviation(angleOf(f), h.rest[i]);
    const double w = double(wingOf(f.nA2, h.fade[2 * i]).s) * wingOf(f.nB2, h.fade[2 * i + 1]).s;
    e += 0.5 * h.k[i] * w * d * d;
  }
  return e;
}

void addRowSums(const HingeView& h, const float* x, std::vector<double>& bound) {
  for (size_t i = 0; i < h.count; ++i) {
    const uint32_t* e = h.ends + 4 * i;
    const V3 x0 = load(x + e[0]), x1 = load(x + e[1]), a = load(x + e[2]), b = load(x + e[3]);
    const Frame f = frameOf(x0, x1, a, b);
    const Wing wa = wingOf(f.nA2, h.fade[2 * i]), wb = wingOf(f.nB2, h.fade[2 * i + 1]);
    const double w = double(wa.s) * wb.s;
    if (w == 0.0) continue;
    // The Gauss-Newton part k sA sB g g^T = k T T^T / (sA sB), g = dtheta/dx.
    const Gradient t = thetaPart(f, x0, a, b, wa, wb);
    const V3 g[4] = {t.g0, t.g1, t.gA, t.gB};
    double len[4], total = 0.0;
    for (int k = 0; k < 4; ++k) total += len[k] = std::sqrt(double(dot(g[k], g[k])) / w);
    for (int k = 0; k < 4; ++k) bound[e[k] / 4] += double(h.k[i]) * len[k] * total;
  }
}

}  // namespace mimic::hinges
