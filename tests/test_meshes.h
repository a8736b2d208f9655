#pragma once
// Small analytic meshes shared by the tests.
#include <cmath>
#include <cstdint>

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

}  // namespace mimic::testing_meshes
