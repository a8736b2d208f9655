#pragma once
// TriangleBvh: a bounding volume hierarchy over a TriMesh's triangles, for the two queries the
// mask transfer needs: the closest ray hit (projecting relaxed control points onto a new face
// along the cylinder's radial direction) and the closest point on the surface (the fallback
// where a ray misses, and the distance of transferred wrinkles to the face).
//
// Built once (median split on the longest axis of the centroids' box, up to 4 triangles a leaf),
// queried in double precision; the mesh's positions are copied, so the tree owns its data.
// Degenerate (zero-area) triangles are kept but never hit by rays; their closest points are
// still correct. Errors (Expected) from build: no triangles, an index out of range, a
// non-finite position.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic {

struct RayHit {
  double t = 0.0;  // the hit is origin + t * direction
  uint32_t triangle = 0;
  glm::dvec3 point{0.0};
  glm::dvec3 barycentric{0.0};  // weights of the triangle's corners 0, 1, 2
};

struct SurfacePointQuery {
  double distance = 0.0;
  uint32_t triangle = 0;
  glm::dvec3 point{0.0};
};

class TriangleBvh {
 public:
  static Expected<TriangleBvh> build(const TriMesh& mesh);

  // The hit with the smallest t in [tMin, tMax] (tMin may be negative to cast both ways:
  // then "smallest" is the smallest |t|); nullopt when the ray misses. direction != 0.
  std::optional<RayHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                  double tMin, double tMax) const;
  // The point of the surface nearest p.
  SurfacePointQuery closestPoint(const glm::dvec3& p) const;

  size_t triangleCount() const { return triangles_.size(); }
  size_t nodeCount() const { return nodes_.size(); }

 private:
  struct Node {
    glm::dvec3 min{0.0}, max{0.0};
    uint32_t first = 0;  // leaf: first index into order_; inner: left child (right = first + 1)
    uint32_t count = 0;  // leaf: number of triangles; 0 for an inner node
  };
  void buildNode(uint32_t index, uint32_t first, uint32_t count,
                 const std::vector<glm::dvec3>& centroids);

  std::vector<glm::dvec3> positions_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
glm::dvec3 closestPointOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                  const glm::dvec3& c);

}  // namespace mimic
