#include "mimic/mask/wrinkle_mask.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

const WrinkleMask& ref() {
  return referenceMask();
}

glm::dvec3 point(const std::string& id) {
  const CharacteristicPoint* p = ref().findPoint(id);
  EXPECT_NE(p, nullptr) << id;
  return p ? pointPosition(ref(), *p) : glm::dvec3(0.0);
}

std::vector<glm::dvec3> wrinkle(const std::string& id) {
  const Wrinkle* w = ref().findWrinkle(id);
  EXPECT_NE(w, nullptr) << id;
  return w ? wrinklePolyline(ref(), *w) : std::vector<glm::dvec3>{};
}

glm::dvec3 mean(const std::vector<glm::dvec3>& pts) {
  glm::dvec3 m(0.0);
  for (const auto& p : pts) m += p;
  return m / double(pts.size());
}

TEST(ReferenceMask, IsValidAndComplete) {
  ASSERT_TRUE(validateMask(ref()).ok());
  EXPECT_EQ(ref().units, "mm");
  for (const std::string& id : requiredWrinkleIds())
    EXPECT_NE(ref().findWrinkle(id), nullptr) << id;
  for (const std::string& id : requiredPointIds()) EXPECT_NE(ref().findPoint(id), nullptr) << id;
  EXPECT_EQ(ref().findWrinkle("nasolabial_l")->kind, BulgeKind::Asymmetric);
  EXPECT_EQ(ref().findWrinkle("marionette_r")->kind, BulgeKind::Asymmetric);
  EXPECT_EQ(ref().findWrinkle("forehead_2")->kind, BulgeKind::Symmetric);
  for (const Wrinkle& w : ref().wrinkles) EXPECT_FALSE(w.actions.empty()) << w.id;
}

TEST(ReferenceMask, HasHumanProportionsInMillimetres) {
  // Anthropometric ranges for an adult: interpupillary-ish eye spacing, face height
  // (chin to hairline), mouth width, nose projection.
  const double eyeSpan = glm::length(point("eye_outer_l") - point("eye_outer_r"));
  EXPECT_GT(eyeSpan, 80.0);
  EXPECT_LT(eyeSpan, 105.0);
  const double faceHeight = point("forehead_top").y - point("chin").y;
  EXPECT_GT(faceHeight, 150.0);
  EXPECT_LT(faceHeight, 200.0);
  const double mouth = glm::length(point("mouth_corner_l") - point("mouth_corner_r"));
  EXPECT_GT(mouth, 40.0);
  EXPECT_LT(mouth, 60.0);
  // The nose tip is the most forward point of the face and stands out of the cheek plane.
  EXPECT_GT(point("nose_tip").z - point("eye_inner_l").z, 15.0);
  for (const glm::dvec3& p : ref().grid.points) EXPECT_LE(p.z, point("nose_tip").z + 1.0);
}

TEST(ReferenceMask, IsMirrorSymmetric) {
  const ControlGrid& g = ref().grid;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const glm::dvec3 a = g.at(i, j), b = g.at(g.nu - 1 - i, j);
      EXPECT_NEAR(a.x, -b.x, 1e-9);
      EXPECT_NEAR(a.y, b.y, 1e-9);
      EXPECT_NEAR(a.z, b.z, 1e-9);
    }
  for (const std::string& id : requiredPointIds()) {
    std::string mirror = id;
    if (id.size() > 2 && id.substr(id.size() - 2) == "_l")
      mirror[id.size() - 1] = 'r';
    else if (id.size() > 2 && id.substr(id.size() - 2) == "_r")
      mirror[id.size() - 1] = 'l';
    const glm::dvec3 a = point(id), b = point(mirror);
    EXPECT_NEAR(a.x, -b.x, 1e-6) << id;
    EXPECT_NEAR(a.y, b.y, 1e-6) << id;
  }
}

TEST(ReferenceMask, LeftIsPlusX) {
  EXPECT_GT(point("eye_outer_l").x, point("eye_inner_l").x);
  EXPECT_GT(point("eye_inner_l").x, 0.0);
  EXPECT_LT(point("mouth_corner_r").x, 0.0);
  EXPECT_GT(point("nose_tip").z, 0.0);  // the face looks toward +Z
}

TEST(ReferenceMask, WrinklesSitWhereTheAtlasPutsThem) {
  const double eyeY = point("eye_outer_l").y;
  // Forehead lines: above the brows, stacked bottom to top, spanning both sides.
  double last = eyeY + 15.0;
  for (const char* id : {"forehead_1", "forehead_2", "forehead_3", "forehead_4"}) {
    const auto w = wrinkle(id);
    EXPECT_GT(mean(w).y, last) << id;
    last = mean(w).y;
    EXPECT_LT(w.front().x, -30.0);
    EXPECT_GT(w.back().x, 30.0);
  }
  // Glabella: between the eyes' inner corners, above the nasion.
  for (const char* id : {"glabella_vertical_l", "glabella_vertical_r"}) {
    const auto w = wrinkle(id);
    EXPECT_LT(std::abs(mean(w).x), point("eye_inner_l").x);
    EXPECT_GT(mean(w).y, point("nasion").y);
  }
  EXPECT_GT(mean(wrinkle("glabella_vertical_l")).x, 0.0);
  // Crow's feet: lateral to the outer eye corner, fanning out (top above bottom).
  for (const char* side : {"l", "r"}) {
    const std::string s = side;
    const glm::dvec3 corner = point("eye_outer_" + s);
    const auto top = wrinkle("crows_feet_" + s + "_1"), bottom = wrinkle("crows_feet_" + s + "_3");
    EXPECT_GT(std::abs(mean(top).x), std::abs(corner.x));
    EXPECT_GT(mean(top).y, mean(bottom).y);
    // Fanning: the spread grows away from the eye.
    const auto lateral = [&](const std::vector<glm::dvec3>& w) {
      return std::abs(w.front().x) > std::abs(w.back().x) ? w.front() : w.back();
    };
    const auto medial = [&](const std::vector<glm::dvec3>& w) {
      return std::abs(w.front().x) > std::abs(w.back().x) ? w.back() : w.front();
    };
    EXPECT_GT(lateral(top).y - lateral(bottom).y, 1.5 * (medial(top).y - medial(bottom).y));
    // Lower eyelid under the eye, between its corners.
    const auto lid = wrinkle("lower_eyelid_" + s);
    EXPECT_LT(mean(lid).y, corner.y);
    EXPECT_LT(std::abs(mean(lid).x), std::abs(corner.x));
    EXPECT_GT(std::abs(mean(lid).x), std::abs(point("eye_inner_" + s).x));
    // Nasolabial fold: from beside the nose wing to beside the mouth corner, lateral to both.
    const auto nl = wrinkle("nasolabial_" + s);
    const glm::dvec3 wing = point("nose_wing_" + s), mouth = point("mouth_corner_" + s);
    const glm::dvec3 upper = nl.front().y > nl.back().y ? nl.front() : nl.back();
    const glm::dvec3 lower = nl.front().y > nl.back().y ? nl.back() : nl.front();
    EXPECT_LT(glm::length(upper - wing), 12.0);
    EXPECT_LT(glm::length(lower - mouth), 15.0);
    EXPECT_GT(std::abs(lower.x), std::abs(mouth.x));
    EXPECT_GT(std::abs(lower.x), std::abs(upper.x));  // it runs down and outward
    // Marionette line: from the mouth corner down toward the jaw.
    const auto ml = wrinkle("marionette_" + s);
    const double top_y = std::max(ml.front().y, ml.back().y);
    EXPECT_LT(std::abs(top_y - mouth.y), 8.0);
    EXPECT_LT(std::min(ml.front().y, ml.back().y), point("lower_lip_mid").y - 10.0);
    // Bunny lines on the side of the nose, between the eyes and the nose tip.
    const auto bl = mean(wrinkle("bunny_" + s));
    EXPECT_LT(bl.y, point("nasion").y);
    EXPECT_GT(bl.y, point("nose_tip").y);
    // Upper perioral lines above the upper lip, beside the midline.
    const auto po = mean(wrinkle("perioral_upper_" + s));
    EXPECT_GT(po.y, point("upper_lip_mid").y - 2.0);
    EXPECT_LT(po.y, point("nose_tip").y);
    EXPECT_LT(std::abs(po.x), std::abs(mouth.x));
  }
  // Mentolabial sulcus between the lower lip and the chin.
  const auto mentolabial = mean(wrinkle("mentolabial"));
  EXPECT_LT(mentolabial.y, point("lower_lip_mid").y);
  EXPECT_GT(mentolabial.y, point("chin").y);
}

TEST(WrinkleMaskValidation, RejectsBrokenMasks) {
  WrinkleMask m = ref();
  m.wrinkles[0].to = m.grid.patchesU() + 3;
  EXPECT_NE(validateMask(m).error().message.find("forehead_1"), std::string::npos);
  m = ref();
  m.wrinkles[1].id = m.wrinkles[0].id;
  EXPECT_NE(validateMask(m).error().message.find("used twice"), std::string::npos);
  m = ref();
  m.grid.points[10].y = std::nan("");
  EXPECT_NE(validateMask(m).error().message.find("non-finite"), std::string::npos);
  m = ref();
  m.points[0].uv = {-1.0, 2.0};
  EXPECT_FALSE(validateMask(m).ok());
  m = ref();
  m.wrinkles[2].emphasis = -1.0;
  EXPECT_FALSE(validateMask(m).ok());
  m = ref();
  m.grid = ControlGrid(3, 3);
  EXPECT_FALSE(validateMask(m).ok());
}

}  // namespace
}  // namespace mimic
