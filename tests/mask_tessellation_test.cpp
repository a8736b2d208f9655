#include "mimic/mask/mask_tessellation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

const MaskMesh& defaultMesh() {
  static const MaskMesh mm = *tessellateMask(referenceMask());
  return mm;
}

TEST(MaskTessellation, DefaultDensityIsAtLeast20kVertices) {
  const MaskMesh& mm = defaultMesh();
  EXPECT_GE(mm.mesh.vertexCount(), 20000u);
  EXPECT_EQ(mm.mesh.vertexCount(), size_t(mm.columns) * size_t(mm.rows));
  EXPECT_EQ(mm.mesh.triangleCount(), size_t(mm.columns - 1) * size_t(mm.rows - 1) * 2);
  EXPECT_TRUE(checkMesh(mm.mesh).ok());
}

TEST(MaskTessellation, DensityIsAParameter) {
  TessellationOptions coarse;
  coarse.samplesPerPatch = 1;
  coarse.wrinkleRefinement = 1;
  const MaskMesh c = *tessellateMask(referenceMask(), coarse);
  const ControlGrid& g = referenceMask().grid;
  EXPECT_EQ(c.columns, g.patchesU() + 1);
  EXPECT_EQ(c.rows, g.patchesV() + 1);
  TessellationOptions fine;
  fine.samplesPerPatch = 5;
  EXPECT_GT(tessellateMask(referenceMask(), fine)->mesh.vertexCount(),
            defaultMesh().mesh.vertexCount());
  TessellationOptions bad;
  bad.samplesPerPatch = 0;
  EXPECT_FALSE(tessellateMask(referenceMask(), bad).ok());
}

TEST(MaskTessellation, VerticesLieOnTheSurfaceWithTheirUv) {
  const MaskMesh& mm = defaultMesh();
  const CardinalSurface s = referenceMask().surface();
  for (size_t k = 0; k < mm.mesh.vertexCount(); k += 37) {
    const glm::vec2 uv = mm.mesh.uvs[k];
    const SurfacePoint sp = s.evaluate(uv.x, uv.y);
    EXPECT_LT(glm::length(glm::dvec3(mm.mesh.positions[k]) - sp.position), 1e-3);
    EXPECT_GT(glm::dot(glm::dvec3(mm.mesh.normals[k]), sp.normal), 0.999);
  }
}

TEST(MaskTessellation, RefinedAroundWrinkleLines) {
  const MaskMesh& mm = defaultMesh();
  const auto spacingAt = [](const std::vector<double>& samples, double x) {
    auto it = std::lower_bound(samples.begin(), samples.end(), x - 1e-9);
    const size_t i = size_t(it - samples.begin());
    return samples[std::min(i + 1, samples.size() - 1)] - samples[i];
  };
  const Wrinkle& forehead = *referenceMask().findWrinkle("forehead_2");
  const Wrinkle& nasolabial = *referenceMask().findWrinkle("nasolabial_l");
  // Near a wrinkle knot the step is `wrinkleRefinement` times finer than far from any.
  const TessellationOptions o;
  EXPECT_NEAR(spacingAt(mm.vSamples, forehead.line),
              1.0 / (o.samplesPerPatch * o.wrinkleRefinement), 0.02);
  EXPECT_NEAR(spacingAt(mm.uSamples, nasolabial.line),
              1.0 / (o.samplesPerPatch * o.wrinkleRefinement), 0.02);
  EXPECT_NEAR(spacingAt(mm.vSamples, 0.5), 1.0 / o.samplesPerPatch, 0.02);
  // Samples are increasing and include every knot exactly.
  for (const auto* samples : {&mm.uSamples, &mm.vSamples}) {
    EXPECT_TRUE(std::is_sorted(samples->begin(), samples->end()));
    for (int k = 0; k <= int(samples->back()); ++k)
      EXPECT_TRUE(std::binary_search(samples->begin(), samples->end(), double(k))) << k;
  }
}

TEST(MaskTessellation, WrinkleVerticesFollowTheirIsolines) {
  const MaskMesh& mm = defaultMesh();
  ASSERT_EQ(mm.wrinkles.size(), referenceMask().wrinkles.size());
  for (const Wrinkle& w : referenceMask().wrinkles) {
    const WrinkleVertices* wv = mm.findWrinkle(w.id);
    ASSERT_NE(wv, nullptr);
    ASSERT_GE(wv->vertices.size(), size_t(w.to - w.from) + 1);
    const glm::vec2 first = mm.mesh.uvs[wv->vertices.front()];
    const glm::vec2 last = mm.mesh.uvs[wv->vertices.back()];
    const glm::dvec2 a = wrinkleStartUv(w), b = wrinkleEndUv(w);
    EXPECT_NEAR(first.x, a.x, 1e-6);
    EXPECT_NEAR(first.y, a.y, 1e-6);
    EXPECT_NEAR(last.x, b.x, 1e-6);
    EXPECT_NEAR(last.y, b.y, 1e-6);
    float prev = -1.0f;
    for (uint32_t v : wv->vertices) {
      const glm::vec2 uv = mm.mesh.uvs[v];
      EXPECT_FLOAT_EQ(w.axis == IsoAxis::U ? uv.x : uv.y, float(w.line));
      const float along = w.axis == IsoAxis::U ? uv.y : uv.x;
      EXPECT_GT(along, prev);  // ordered along the wrinkle
      prev = along;
    }
  }
}

TEST(MaskTessellation, MeshIsMirrorSymmetric) {
  const MaskMesh& mm = defaultMesh();
  for (int r = 0; r < mm.rows; r += 7)
    for (int c = 0; c < mm.columns; ++c) {
      const glm::vec3 a = mm.mesh.positions[mm.vertex(c, r)];
      const glm::vec3 b = mm.mesh.positions[mm.vertex(mm.columns - 1 - c, r)];
      EXPECT_NEAR(a.x, -b.x, 1e-3);
      EXPECT_NEAR(a.y, b.y, 1e-3);
      EXPECT_NEAR(a.z, b.z, 1e-3);
    }
  // Mirrored triangles exist: the multiset of mirrored triangle centroids matches.
  std::map<std::tuple<int, int, int>, int> count;
  const auto key = [](glm::vec3 p) {
    return std::make_tuple(int(std::lround(p.x * 100)), int(std::lround(p.y * 100)),
                           int(std::lround(p.z * 100)));
  };
  for (const auto& t : mm.mesh.triangles) {
    glm::vec3 c =
        (mm.mesh.positions[t[0]] + mm.mesh.positions[t[1]] + mm.mesh.positions[t[2]]) / 3.0f;
    count[key(c)]++;
    count[key({-c.x, c.y, c.z})]--;
  }
  int unmatched = 0;
  for (const auto& [k, n] : count) unmatched += std::abs(n);
  EXPECT_LT(unmatched, int(mm.mesh.triangleCount() / 200));  // rounding at the 0.01 mm grid
}

TEST(MaskTessellation, TrianglesFaceOutward) {
  const MaskMesh& mm = defaultMesh();
  size_t agree = 0;
  for (const auto& t : mm.mesh.triangles) {
    const glm::vec3 n = glm::cross(mm.mesh.positions[t[1]] - mm.mesh.positions[t[0]],
                                   mm.mesh.positions[t[2]] - mm.mesh.positions[t[0]]);
    if (glm::dot(n, mm.mesh.normals[t[0]]) > 0) ++agree;
  }
  EXPECT_EQ(agree, mm.mesh.triangleCount());
  // At the nose tip the outward normal looks forward (+Z).
  const PointVertex* tip = nullptr;
  for (const PointVertex& p : mm.points)
    if (p.id == "nose_tip") tip = &p;
  ASSERT_NE(tip, nullptr);
  EXPECT_GT(mm.mesh.normals[tip->vertex].z, 0.9f);
}

}  // namespace
}  // namespace mimic
