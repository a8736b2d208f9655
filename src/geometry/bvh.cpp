#include "mimic/geometry/bvh.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

namespace mimic {

namespace {

constexpr uint32_t kLeafSize = 4;

// Ray/box slab test restricted to [t0, t1]; returns false when the interval empties.
bool rayHitsBox(const glm::dvec3& o, const glm::dvec3& invD, const glm::dvec3& mn,
                const glm::dvec3& mx, double t0, double t1) {
  for (int a = 0; a < 3; ++a) {
    double ta = (mn[a] - o[a]) * invD[a];
    double tb = (mx[a] - o[a]) * invD[a];
    if (std::isnan(ta) || std::isnan(tb)) {  // direction 0 on this axis, origin on a slab face
      if (o[a] < mn[a] || o[a] > mx[a]) return false;
      continue;
    }
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

double boxDistance2(const glm::dvec3& p, const glm::dvec3& mn, const glm::dvec3& mx) {
  const glm::dvec3 d = glm::max(glm::max(mn - p, p - mx), glm::dvec3(0.0));
  return glm::dot(d, d);
}

}  // namespace

glm::dvec3 closestPointOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                  const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate triangle: the nearest of its three edges' end points
    const glm::dvec3* best = &a;
    for (const glm::dvec3* q : {&b, &c})
      if (glm::length(p - *q) < glm::length(p - *best)) best = q;
    return *best;
  }
  const double denom = 1.0 / sum;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

Expected<TriangleBvh> TriangleBvh::build(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return Error{"BVH: the mesh has no triangles"};
  TriangleBvh bvh;
  bvh.positions_.reserve(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3& p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return Error{"BVH: vertex " + std::to_string(i) + " is not finite"};
    bvh.positions_.emplace_back(p);
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= mesh.positions.size())
        return Error{"BVH: triangle " + std::to_string(t) + " indexes a missing vertex"};
  bvh.triangles_ = mesh.triangles;
  std::vector<glm::dvec3> centroids;
  centroids.reserve(bvh.triangles_.size());
  for (const auto& t : bvh.triangles_)
    centroids.push_back((bvh.positions_[t[0]] + bvh.positions_[t[1]] + bvh.positions_[t[2]]) / 3.0);
  bvh.order_.resize(bvh.triangles_.size());
  for (uint32_t i = 0; i < bvh.order_.size(); ++i) bvh.order_[i] = i;
  bvh.nodes_.reserve(2 * bvh.triangles_.size() / kLeafSize + 2);
  bvh.nodes_.emplace_back();
  bvh.buildNode(0, 0, uint32_t(bvh.triangles_.size()), centroids);
  return bvh;
}

// Fills nodes_[index] for order_[first .. first + count), children appended depth first.
void TriangleBvh::buildNode(uint32_t index, uint32_t first, uint32_t count,
                            const std::vector<glm::dvec3>& centroids) {
  glm::dvec3 mn(std::numeric_limits<double>::infinity()), mx(-mn);
  glm::dvec3 cmn = mn, cmx = mx;
  for (uint32_t i = first; i < first + count; ++i) {
    for (uint32_t v : triangles_[order_[i]]) {
      mn = glm::min(mn, positions_[v]);
      mx = glm::max(mx, positions_[v]);
    }
    cmn = glm::min(cmn, centroids[order_[i]]);
    cmx = glm::max(cmx, centroids[order_[i]]);
  }
  nodes_[index].min = mn;
  nodes_[index].max = mx;
  const glm::dvec3 extent = cmx - cmn;
  if (count <= kLeafSize || std::max({extent.x, extent.y, extent.z}) <= 0.0) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return;
  }
  const int axis =
      extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  const uint32_t half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  const uint32_t left = uint32_t(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[index].first = left;
  nodes_[index].count = 0;
  buildNode(left, first, half, centroids);
  buildNode(left + 1, first + half, count - half, centroids);
}

std::optional<RayHit> TriangleBvh::intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                             double tMin, double tMax) const {
  assert(glm::length(direction) > 0.0);
  const glm::dvec3 invD = 1.0 / direction;
  std::optional<RayHit> best;
  double bestAbs = std::numeric_limits<double>::infinity();
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const double t0 = std::max(tMin, -bestAbs), t1 = std::min(tMax, bestAbs);
    if (!rayHitsBox(origin, invD, node.min, node.max, t0, t1)) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = node.first + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      const glm::dvec3 &a = positions_[tri[0]], &b = positions_[tri[1]], &c = positions_[tri[2]];
      // Moller-Trumbore.
      const glm::dvec3 e1 = b - a, e2 = c - a;
      const glm::dvec3 pv = glm::cross(direction, e2);
      const double det = glm::dot(e1, pv);
      if (std::abs(det) < 1e-14 * glm::length(e1) * glm::length(e2) * glm::length(direction))
        continue;  // parallel or degenerate
      const double inv = 1.0 / det;
      const glm::dvec3 tv = origin - a;
      const double u = glm::dot(tv, pv) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const glm::dvec3 qv = glm::cross(tv, e1);
      const double v = glm::dot(direction, qv) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = glm::dot(e2, qv) * inv;
      if (t < tMin || t > tMax || std::abs(t) >= bestAbs) continue;
      bestAbs = std::abs(t);
      best = RayHit{t, order_[i], origin + t * direction, glm::dvec3(1.0 - u - v, u, v)};
    }
  }
  return best;
}

SurfacePointQuery TriangleBvh::closestPoint(const glm::dvec3& p) const {
  SurfacePointQuery best;
  double best2 = std::numeric_limits<double>::infinity();
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (boxDistance2(p, node.min, node.max) >= best2) continue;
    if (node.count == 0) {
      // Visit the nearer child first (pushed last) so the bound tightens early.
      const Node &l = nodes_[node.first], &r = nodes_[node.first + 1];
      const bool leftNearer = boxDistance2(p, l.min, l.max) <= boxDistance2(p, r.min, r.max);
      stack[top++] = leftNearer ? node.first + 1 : node.first;
      stack[top++] = leftNearer ? node.first : node.first + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      const glm::dvec3 q =
          closestPointOnTriangle(p, positions_[tri[0]], positions_[tri[1]], positions_[tri[2]]);
      const double d2 = glm::dot(q - p, q - p);
      if (d2 < best2) {
        best2 = d2;
        best = SurfacePointQuery{std::sqrt(d2), order_[i], q};
      }
    }
  }
  return best;
}

}  // namespace mimic
