#pragma once
// Small analytic meshes and geometric checks shared by the tests.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"

namespace mimic::testing_meshes {

// A UV sphere about the origin with analytic normals, poles on Y, counter-clockwise outside.
inline TriMesh makeSphere(float radius, int rings, int segments) {
  TriMesh m;
  for (int i = 0; i <= rings; ++i) {
    const float theta = float(M_PI) * float(i) / float(rings);
    for (int j = 0; j <= segments; ++j) {
      const float phi = 2.0f * float(M_PI) * float(j) / float(segments);
      const glm::vec3 n(std::sin(theta) * std::sin(phi), std::cos(theta),
                        std::sin(theta) * std::cos(phi));
      m.positions.push_back(radius * n);
      m.normals.push_back(n);
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = uint32_t(i * (segments + 1) + j), b = a + uint32_t(segments) + 1;
      if (i != 0) m.triangles.push_back({a, b, a + 1});
      if (i != rings - 1) m.triangles.push_back({a + 1, b, b + 1});
    }
  return m;
}

// Whether segment pq crosses triangle abc (Moller-Trumbore on the segment, in double).
inline bool segmentCrosses(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a,
                           const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 d = q - p, e1 = b - a, e2 = c - a, h = glm::cross(d, e2);
  const double det = glm::dot(e1, h);
  if (std::abs(det) < 1e-18) return false;
  const glm::dvec3 s = p - a, k = glm::cross(s, e1);
  const double u = glm::dot(s, h) / det, v = glm::dot(d, k) / det, t = glm::dot(e2, k) / det;
  return u >= 0 && v >= 0 && u + v <= 1 && t >= 0 && t <= 1;
}

// Two triangles without a common vertex intersect where an edge of one crosses the other.
inline bool trianglesIntersect(const std::vector<glm::vec3>& p, const std::array<uint32_t, 3>& x,
                               const std::array<uint32_t, 3>& y) {
  for (int k = 0; k < 3; ++k) {
    if (segmentCrosses(p[x[k]], p[x[(k + 1) % 3]], p[y[0]], p[y[1]], p[y[2]])) return true;
    if (segmentCrosses(p[y[k]], p[y[(k + 1) % 3]], p[x[0]], p[x[1]], p[x[2]])) return true;
  }
  return false;
}

}  // namespace mimic::testing_meshes
