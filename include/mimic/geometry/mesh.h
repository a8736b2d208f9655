#pragma once
// TriMesh: Mimic's triangle mesh, as plain structure-of-arrays data.
//
// Contract: `positions` has one entry per vertex; `normals` and `uvs` are either empty or have
// exactly one entry per vertex; `triangles` index into `positions`, counter-clockwise seen from
// outside (the normal side). Units are millimetres, right-handed, +Y up, faces look toward +Z.
// The struct owns no derived state: functions below compute what they need.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/util/expected.h"

namespace mimic {

struct TriMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<std::array<uint32_t, 3>> triangles;

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return triangles.size(); }
};

struct Aabb {
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
  glm::vec3 size() const { return max - min; }
  glm::vec3 center() const { return 0.5f * (min + max); }
};

// Bounding box of the positions; a zero box for an empty mesh.
Aabb boundingBox(const std::vector<glm::vec3>& positions);

// Area-weighted vertex normals (unit length; +Z for an isolated vertex).
std::vector<glm::vec3> computeVertexNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::array<uint32_t, 3>>& triangles);

struct MeshCheckOptions {
  bool requireManifold = true;  // every edge in at most two triangles, consistently oriented
  bool allowEmpty = false;
};

// Checks what outside data can get wrong: non-finite coordinates, out-of-range or repeated
// indices, attribute arrays of the wrong size, non-manifold edges. The error says which element.
Status checkMesh(const TriMesh& mesh, const MeshCheckOptions& options = {});

// Number of edges shared by more than two triangles or by two triangles of the same orientation.
size_t countNonManifoldEdges(const std::vector<std::array<uint32_t, 3>>& triangles);

}  // namespace mimic
