#include "mimic/geometry/mesh.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace mimic {

Aabb boundingBox(const std::vector<glm::vec3>& positions) {
  if (positions.empty()) return {};
  Aabb box{positions[0], positions[0]};
  for (const glm::vec3& p : positions) {
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

std::vector<glm::vec3> computeVertexNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::array<uint32_t, 3>>& triangles) {
  // Accumulated in double: float cross products of huge (but finite) coordinates overflow.
  std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
  for (const auto& t : triangles) {
    const glm::dvec3 p0(positions[t[0]]), p1(positions[t[1]]), p2(positions[t[2]]);
    // The unnormalised cross product weights each face by twice its area.
    const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    for (uint32_t v : t) sum[v] += n;
  }
  std::vector<glm::vec3> normals(positions.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double len = glm::length(sum[i]);
    normals[i] =
        len > 0.0 && std::isfinite(len) ? glm::vec3(sum[i] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return normals;
}

size_t countNonManifoldEdges(const std::vector<std::array<uint32_t, 3>>& triangles) {
  // Directed half-edges sorted by their undirected key: a manifold, consistently oriented mesh
  // has at most one half-edge per direction, and at most two per undirected edge.
  struct HalfEdge {
    uint64_t key;
    bool forward;
  };
  std::vector<HalfEdge> edges;
  edges.reserve(triangles.size() * 3);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      const uint32_t lo = std::min(a, b), hi = std::max(a, b);
      edges.push_back({(uint64_t(lo) << 32) | hi, a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.forward < y.forward;
  });
  size_t bad = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const size_t n = j - i;
    if (n > 2 || (n == 2 && edges[i].forward == edges[i + 1].forward)) ++bad;
    i = j;
  }
  return bad;
}

Status checkMesh(const TriMesh& mesh, const MeshCheckOptions& options) {
  const size_t nv = mesh.positions.size();
  if (!options.allowEmpty && (nv == 0 || mesh.triangles.empty()))
    return Error{"mesh is empty (" + std::to_string(nv) + " vertices, " +
                 std::to_string(mesh.triangles.size()) + " triangles)"};
  if (!mesh.normals.empty() && mesh.normals.size() != nv)
    return Error{"has " + std::to_string(mesh.normals.size()) + " normals for " +
                 std::to_string(nv) + " vertices"};
  if (!mesh.uvs.empty() && mesh.uvs.size() != nv)
    return Error{"has " + std::to_string(mesh.uvs.size()) + " texture coordinates for " +
                 std::to_string(nv) + " vertices"};
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return Error{"vertex " + std::to_string(i) + " has a non-finite coordinate"};
  }
  for (size_t i = 0; i < mesh.normals.size(); ++i) {
    const glm::vec3& n = mesh.normals[i];
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
      return Error{"normal " + std::to_string(i) + " has a non-finite coordinate"};
  }
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    for (uint32_t v : t)
      if (v >= nv)
        return Error{"triangle " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                     ", but there are only " + std::to_string(nv) + " vertices"};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return Error{"triangle " + std::to_string(f) + " repeats a vertex"};
  }
  if (options.requireManifold) {
    const size_t bad = countNonManifoldEdges(mesh.triangles);
    if (bad > 0)
      return Error{"mesh is not manifold: " + std::to_string(bad) +
                   " edges are shared by more than two triangles or by two triangles of the "
                   "same orientation"};
  }
  return {};
}

}  // namespace mimic
