#include "mimic/geometry/mesh.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace mimic {
namespace {

// A tetrahedron, outward-oriented.
TriMesh tetra() {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(Mesh, NormalsPointOutwardAndAreUnitLength) {
  const TriMesh m = tetra();
  const auto n = computeVertexNormals(m.positions, m.triangles);
  const glm::vec3 centre(0.25f);
  for (size_t i = 0; i < n.size(); ++i) {
    EXPECT_NEAR(glm::length(n[i]), 1.0f, 1e-6f);
    EXPECT_GT(glm::dot(n[i], m.positions[i] - centre), 0.0f);
  }
  // Huge but finite coordinates must not overflow into NaN (found by the mesh fuzzers).
  TriMesh big = m;
  for (auto& p : big.positions) p *= 1e30f;
  for (const glm::vec3& v : computeVertexNormals(big.positions, big.triangles))
    EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
}

TEST(Mesh, BoundingBox) {
  const Aabb b = boundingBox(tetra().positions);
  EXPECT_EQ(b.min, glm::vec3(0.0f));
  EXPECT_EQ(b.max, glm::vec3(1.0f));
  EXPECT_EQ(boundingBox({}).size(), glm::vec3(0.0f));
}

TEST(Mesh, CheckFindsWhatOutsideDataGetsWrong) {
  EXPECT_TRUE(checkMesh(tetra()).ok());
  TriMesh m = tetra();
  m.positions[2].y = std::nanf("");
  EXPECT_NE(checkMesh(m).error().message.find("vertex 2"), std::string::npos);
  m = tetra();
  m.triangles[1][2] = 7;
  EXPECT_NE(checkMesh(m).error().message.find("triangle 1 uses vertex 7"), std::string::npos);
  m = tetra();
  m.triangles[0] = {1, 1, 2};
  EXPECT_NE(checkMesh(m).error().message.find("repeats"), std::string::npos);
  m = tetra();
  m.normals = {{0, 0, 1}};
  EXPECT_FALSE(checkMesh(m).ok());
  EXPECT_FALSE(checkMesh(TriMesh{}).ok());
  MeshCheckOptions allowEmpty;
  allowEmpty.allowEmpty = true;
  EXPECT_TRUE(checkMesh(TriMesh{}, allowEmpty).ok());
}

TEST(Mesh, NonManifoldEdgesAreCounted) {
  EXPECT_EQ(countNonManifoldEdges(tetra().triangles), 0u);
  // A fin: three triangles on one edge.
  std::vector<std::array<uint32_t, 3>> fin = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_EQ(countNonManifoldEdges(fin), 1u);
  // Two triangles with the same orientation on an edge (a flipped neighbour).
  std::vector<std::array<uint32_t, 3>> flipped = {{0, 1, 2}, {0, 1, 3}};
  EXPECT_EQ(countNonManifoldEdges(flipped), 1u);
  TriMesh m = tetra();
  m.positions.push_back({2, 2, 2});
  m.triangles.push_back({0, 1, 4});
  EXPECT_NE(checkMesh(m).error().message.find("not manifold"), std::string::npos);
  MeshCheckOptions loose;
  loose.requireManifold = false;
  EXPECT_TRUE(checkMesh(m, loose).ok());
}

}  // namespace
}  // namespace mimic
