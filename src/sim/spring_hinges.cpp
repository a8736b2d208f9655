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

// dtheta/dx of the four corners, with |nA|^2 and |nB|^2 floored.
struct Gradient {
  V3 g0, g1, gA, gB;
};
inline Gradient gradientOf(const Frame& f, V3 x0, V3 a, V3 b, float floorA, float floorB) {
  const float len = std::sqrt(f.e2);
  Gradient g;
  g.gA = (-len / std::max(f.nA2, floorA)) * f.nA;
  g.gB = (-len / std::max(f.nB2, floorB)) * f.nB;
  const float inv = f.e2 > 0.0f ? 1.0f / f.e2 : 0.0f;
  const float sA = dot(a - x0, f.e) * inv, sB = dot(b - x0, f.e) * inv;
  g.g0 = (-(1.0f - sA)) * g.gA + (-(1.0f - sB)) * g.gB;
  g.g1 = (-sA) * g.gA + (-sB) * g.gB;
  return g;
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
    const float c = h.k[i] * deviation(angleOf(f), h.rest[i]);
    if (c == 0.0f) continue;  // at rest exactly: nothing to add (and no -0 to add)
    const Gradient d = gradientOf(f, x0, a, b, h.floor[2 * i], h.floor[2 * i + 1]);
    addTo(g + e[0], c * d.g0);
    addTo(g + e[1], c * d.g1);
    addTo(g + e[2], c * d.gA);
    addTo(g + e[3], c * d.gB);
  }
}

void sweepPass(const void* data, const float* x, float* g) {
  addMinusForces(*static_cast<const HingeView*>(data), x, g);
}

double energy(const HingeView& h, const float* x) {
  double e = 0.0;
  for (size_t i = 0; i < h.count; ++i) {
    const uint32_t* c = h.ends + 4 * i;
    const double d = deviation(dihedralAngle(x + c[0], x + c[1], x + c[2], x + c[3]), h.rest[i]);
    e += 0.5 * h.k[i] * d * d;
  }
  return e;
}

void addRowSums(const HingeView& h, const float* x, std::vector<double>& bound) {
  for (size_t i = 0; i < h.count; ++i) {
    const uint32_t* e = h.ends + 4 * i;
    const V3 x0 = load(x + e[0]), x1 = load(x + e[1]), a = load(x + e[2]), b = load(x + e[3]);
    const Frame f = frameOf(x0, x1, a, b);
    const Gradient d = gradientOf(f, x0, a, b, h.floor[2 * i], h.floor[2 * i + 1]);
    const V3 g[4] = {d.g0, d.g1, d.gA, d.gB};
    double len[4], total = 0.0;
    for (int k = 0; k < 4; ++k) total += len[k] = std::sqrt(double(dot(g[k], g[k])));
    for (int k = 0; k < 4; ++k) bound[e[k] / 4] += double(h.k[i]) * len[k] * total;
  }
}

}  // namespace mimic::hinges
