// Skin quality: under the expression presets the sprung skin must stretch, compress and fold
// smoothly, never turn triangles over (a triangle folded onto its neighbour reads as a black
// crack in a render, and no wrinkle bulge can sit on it). Measured on the default face.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/sim/face_rig.h"

namespace mimic {
namespace {

glm::vec3 faceNormal(const std::vector<glm::vec3>& p, const std::array<uint32_t, 3>& t) {
  const glm::vec3 n = glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
  const float l = glm::length(n);
  return l > 0.0f ? n / l : glm::vec3(0.0f);
}

// The triangles whose normal turned by more than 90 degrees from the rest mesh's.
std::vector<size_t> turnedOver(const TriMesh& rest, const std::vector<glm::vec3>& posed) {
  std::vector<size_t> out;
  for (size_t f = 0; f < rest.triangles.size(); ++f) {
    const auto& t = rest.triangles[f];
    if (glm::dot(faceNormal(rest.positions, t), faceNormal(posed, t)) < 0.0f) out.push_back(f);
  }
  return out;
}

FaceRig& defaultRig() {
  static FaceRig rig = *FaceRig::create(referenceMask());
  return rig;
}

std::vector<glm::vec3> settledUnder(const std::string& expression) {
  FaceRig& rig = defaultRig();
  rig.resetToRest();
  EXPECT_TRUE(rig.setExpression(expression).ok());
  rig.settle();
  return rig.positions();
}

TEST(SkinQuality, ExpressionPresetsTurnNoTriangleOver) {
  const TriMesh& rest = defaultRig().restMesh().mesh;
  for (const char* e : {"neutral", "disgust", "surprise", "happiness_1", "scepticism", "really"})
    EXPECT_EQ(turnedOver(rest, settledUnder(e)).size(), 0u) << e;
}

TEST(SkinQuality, TheBroadSmileFoldsOnlyAlongTheNasolabialLine) {
  // happiness_2 pulls the mouth corners up and out with four muscles at once, and the cheek
  // folds over the nasolabial line as a real one does, but more sharply than the grid can
  // resolve: a few triangles there turn over (docs/muscles.md, known limits). Nowhere else.
  const TriMesh& rest = defaultRig().restMesh().mesh;
  const std::vector<size_t> turned = turnedOver(rest, settledUnder("happiness_2"));
  size_t elsewhere = 0;
  for (size_t f : turned) {
    const auto& t = rest.triangles[f];
    const glm::vec3 c = (rest.positions[t[0]] + rest.positions[t[1]] + rest.positions[t[2]]) / 3.0f;
    // Beside the mouth corners, between the nose wing and the corner.
    const bool nasolabial =
        std::abs(c.x) > 15.0f && std::abs(c.x) < 40.0f && c.y < -35.0f && c.y > -75.0f;
    if (!nasolabial) ++elsewhere;
  }
  EXPECT_EQ(elsewhere, 0u);
  EXPECT_LT(turned.size(), rest.triangles.size() / 500);  // under 0.2 % of the skin
}

}  // namespace
}  // namespace mimic
