#include "mimic/mask/mask_tessellation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/sim/spring_solver.h"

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
  // The skin and the mouth's strip together are the whole grid.
  EXPECT_EQ(mm.mesh.triangleCount() + mm.mouthTriangles.size(),
            size_t(mm.columns - 1) * size_t(mm.rows - 1) * 2);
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

// Grid (column, row) of a vertex.
std::pair<int, int> cell(const MaskMesh& mm, uint32_t v) {
  return {int(v) % mm.columns, int(v) / mm.columns};
}

TEST(MaskTessellation, TheMouthLineIsCutBetweenTheCorners) {
  const MaskMesh& mm = defaultMesh();
  ASSERT_TRUE(mm.mouth.has_value());
  const MouthSlit& m = *mm.mouth;
  // The slit's row and its ends are the corners' vertices.
  uint32_t left = 0, right = 0;
  for (const PointVertex& p : mm.points) {
    if (p.id == "mouth_corner_l") left = p.vertex;
    if (p.id == "mouth_corner_r") right = p.vertex;
  }
  EXPECT_EQ(left, mm.vertex(m.lastColumn, m.row));
  EXPECT_EQ(right, mm.vertex(m.firstColumn, m.row));
  // On the mouth line's knot (v = 8 on the reference mask).
  EXPECT_EQ(mm.vSamples[size_t(m.row)], std::round(mm.vSamples[size_t(m.row)]));
  // Two triangles per quad of the strip, between the two rows and the two corners only.
  EXPECT_EQ(mm.mouthTriangles.size(), size_t(2 * (m.lastColumn - m.firstColumn)));
  for (const auto& t : mm.mouthTriangles)
    for (uint32_t v : t) {
      const auto [c, r] = cell(mm, v);
      EXPECT_TRUE(r == m.row || r == m.row - 1);
      EXPECT_GE(c, m.firstColumn);
      EXPECT_LE(c, m.lastColumn);
    }
  // None of them is left in the skin, and they face outward like the skin.
  std::set<std::array<uint32_t, 3>> skin(mm.mesh.triangles.begin(), mm.mesh.triangles.end());
  for (const auto& t : mm.mouthTriangles) {
    EXPECT_EQ(skin.count(t), 0u);
    const glm::vec3 n = glm::cross(mm.mesh.positions[t[1]] - mm.mesh.positions[t[0]],
                                   mm.mesh.positions[t[2]] - mm.mesh.positions[t[0]]);
    EXPECT_GT(glm::dot(n, mm.mesh.normals[t[0]]), 0.0f);
  }
  // The vertices are the grid's, in the grid's order: the cut adds and moves none.
  EXPECT_EQ(mm.mesh.vertexCount(), size_t(mm.columns) * size_t(mm.rows));
  TessellationOptions closed;
  closed.mouthOpening = false;
  const MaskMesh whole = *tessellateMask(referenceMask(), closed);
  EXPECT_FALSE(whole.mouth.has_value());
  EXPECT_TRUE(whole.mouthTriangles.empty());
  EXPECT_EQ(whole.mesh.positions, mm.mesh.positions);
  EXPECT_EQ(whole.mesh.uvs, mm.mesh.uvs);
  EXPECT_EQ(whole.mesh.triangleCount(), mm.mesh.triangleCount() + mm.mouthTriangles.size());
}

TEST(MaskTessellation, NoSpringCrossesTheMouth) {
  const MaskMesh& mm = defaultMesh();
  ASSERT_TRUE(mm.mouth.has_value());
  const MouthSlit& m = *mm.mouth;
  const SpringModel model = *buildSpringModel(mm.mesh);
  size_t crossing = 0, lipSprings = 0;
  for (size_t s = 0; s < model.springCount(); ++s) {
    const auto [ca, ra] = cell(mm, model.order[model.springA[s]]);
    const auto [cb, rb] = cell(mm, model.order[model.springB[s]]);
    // A spring from the upper lip's side (row >= m.row) to the lower lip's (row < m.row)
    // crosses between the rows somewhere between its columns: it must not be strictly
    // inside the opening.
    if ((ra >= m.row) == (rb >= m.row)) continue;
    ++lipSprings;
    if (std::max(ca, cb) > m.firstColumn && std::min(ca, cb) < m.lastColumn) ++crossing;
  }
  EXPECT_EQ(crossing, 0u);
  EXPECT_GT(lipSprings, 0u);  // the skin beyond the corners still holds together
  // Without the cut the same count finds the springs that held the lips together.
  TessellationOptions closed;
  closed.mouthOpening = false;
  const MaskMesh whole = *tessellateMask(referenceMask(), closed);
  const SpringModel wholeModel = *buildSpringModel(whole.mesh);
  size_t wholeCrossing = 0;
  for (size_t s = 0; s < wholeModel.springCount(); ++s) {
    const auto [ca, ra] = cell(whole, wholeModel.order[wholeModel.springA[s]]);
    const auto [cb, rb] = cell(whole, wholeModel.order[wholeModel.springB[s]]);
    if ((ra >= m.row) != (rb >= m.row) && std::max(ca, cb) > m.firstColumn &&
        std::min(ca, cb) < m.lastColumn)
      ++wholeCrossing;
  }
  EXPECT_GT(wholeCrossing, size_t(3 * (m.lastColumn - m.firstColumn)));
}

TEST(MaskTessellation, TheMouthIsMirrorSymmetric) {
  const MaskMesh& mm = defaultMesh();
  ASSERT_TRUE(mm.mouth.has_value());
  EXPECT_EQ(mm.mouth->firstColumn, mm.columns - 1 - mm.mouth->lastColumn);
  // Every mouth triangle's mirror image (the columns reflected) is a mouth triangle.
  const auto mirrored = [&](const std::array<uint32_t, 3>& t) {
    std::set<uint32_t> out;
    for (uint32_t v : t) {
      const auto [c, r] = cell(mm, v);
      out.insert(mm.vertex(mm.columns - 1 - c, r));
    }
    return out;
  };
  std::set<std::set<uint32_t>> strip;
  for (const auto& t : mm.mouthTriangles) strip.insert(std::set<uint32_t>(t.begin(), t.end()));
  for (const auto& t : mm.mouthTriangles) EXPECT_EQ(strip.count(mirrored(t)), 1u);
}

TEST(MaskTessellation, NoMouthWithoutBothCorners) {
  WrinkleMask mask = referenceMask();
  std::erase_if(mask.points, [](const CharacteristicPoint& p) { return p.id == "mouth_corner_l"; });
  const MaskMesh mm = *tessellateMask(mask);
  EXPECT_FALSE(mm.mouth.has_value());
  EXPECT_TRUE(mm.mouthTriangles.empty());
  EXPECT_EQ(mm.mesh.triangleCount(), size_t(mm.columns - 1) * size_t(mm.rows - 1) * 2);
  // Corners on one quad give no opening either (nothing between the two corner edges).
  WrinkleMask narrow = referenceMask();
  for (CharacteristicPoint& p : narrow.points)
    if (p.id == "mouth_corner_l" || p.id == "mouth_corner_r") p.uv.x = 21.0;
  EXPECT_FALSE(tessellateMask(narrow)->mouth.has_value());
}

}  // namespace
}  // namespace mimic
