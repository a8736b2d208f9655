// Mask transfer (section 3.2): onto a face made from the reference mask itself, stretched,
// rotated, moved and re-triangulated, whose exact characteristic points are known.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/transfer/mask_transfer.h"

namespace mimic {
namespace {

struct Transform {
  glm::dmat3 linear;
  glm::dvec3 offset;
  glm::dvec3 apply(const glm::dvec3& p) const { return linear * p + offset; }
};

Transform testTransform() {
  const glm::dmat4 rot =
      glm::rotate(glm::dmat4(1.0), glm::radians(20.0), glm::normalize(glm::dvec3(1, 2, 0.5)));
  const glm::dmat3 scale(glm::dvec3(0.9, 0, 0), glm::dvec3(0, 1.1, 0), glm::dvec3(0, 0, 1));
  return {glm::dmat3(rot) * scale, glm::dvec3(30.0, -12.0, 55.0)};
}

TriMesh newFace(const Transform& t, int samplesPerPatch) {
  TessellationOptions o;
  o.samplesPerPatch = samplesPerPatch;
  Expected<MaskMesh> m = tessellateMask(referenceMask(), o);
  EXPECT_TRUE(m.ok());
  TriMesh face = m->mesh;
  for (glm::vec3& p : face.positions) p = glm::vec3(t.apply(glm::dvec3(p)));
  face.normals.clear();
  return face;
}

Landmarks newLandmarks(const Transform& t) {
  Landmarks lm;
  lm.source = "landmarks.json";
  const WrinkleMask& mask = referenceMask();
  for (const std::string& id : requiredPointIds()) {
    lm.ids.push_back(id);
    lm.positions.push_back(t.apply(pointPosition(mask, *mask.findPoint(id))));
  }
  return lm;
}

glm::dvec3 wrinkleMid(const WrinkleMask& mask, const std::string& id) {
  const std::vector<glm::dvec3> line = wrinklePolyline(mask, *mask.findWrinkle(id));
  return line[line.size() / 2];
}

void checkTransfer(const Transform& t, int samplesPerPatch) {
  const TriMesh face = newFace(t, samplesPerPatch);
  const Landmarks lm = newLandmarks(t);
  Expected<TransferResult> r = transferMask(referenceMask(), face, lm);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const TransferReport& rep = r->report;
  std::cout << "samplesPerPatch " << samplesPerPatch << " (" << face.vertexCount()
            << " vertices): max landmark residual " << rep.maxLandmarkResidual
            << " mm, wrinkle distance mean " << rep.meanWrinkleDistance << " max "
            << rep.maxWrinkleDistance << " mm, ray fraction " << rep.rayFraction << ", iterations "
            << rep.relaxation.iterations << ", energy " << rep.relaxation.initialEnergy << " -> "
            << rep.relaxation.finalEnergy << ", " << rep.seconds << " s\n";
  EXPECT_TRUE(rep.relaxation.converged) << rep.relaxation.reason;
  EXPECT_LE(rep.relaxation.finalEnergy, rep.relaxation.initialEnergy);
  EXPECT_EQ(rep.landmarks.size(), lm.size());
  EXPECT_LT(rep.maxLandmarkResidual, 2.0);
  EXPECT_LT(rep.meanWrinkleDistance, 0.5);
  EXPECT_LT(rep.maxWrinkleDistance, 2.0);
  EXPECT_GT(rep.rayFraction, 0.9);
  EXPECT_TRUE(validateMask(r->mask).ok());
  // Same wrinkles and points, same (u, v).
  ASSERT_EQ(r->mask.wrinkles.size(), referenceMask().wrinkles.size());
  ASSERT_EQ(r->mask.points.size(), referenceMask().points.size());
  for (size_t i = 0; i < r->mask.points.size(); ++i)
    EXPECT_EQ(r->mask.points[i].uv, referenceMask().points[i].uv);
  // Wrinkles keep their place relative to the landmarks, in the face's own up direction.
  const glm::dvec3 up = glm::normalize(t.linear * glm::dvec3(0, 1, 0));
  const glm::dvec3 eyes = 0.5 * (*lm.find("eye_inner_l") + *lm.find("eye_inner_r"));
  EXPECT_GT(glm::dot(wrinkleMid(r->mask, "forehead_1") - eyes, up), 5.0);
  const std::vector<glm::dvec3> naso =
      wrinklePolyline(r->mask, *r->mask.findWrinkle("nasolabial_l"));
  const glm::dvec3 top =
      glm::dot(naso.front(), up) > glm::dot(naso.back(), up) ? naso.front() : naso.back();
  const glm::dvec3 bottom = top == naso.front() ? naso.back() : naso.front();
  const glm::dvec3 wing = *lm.find("nose_wing_l"), corner = *lm.find("mouth_corner_l");
  EXPECT_LT(glm::length(top - wing), glm::length(top - corner));
  EXPECT_LT(glm::length(bottom - corner), glm::length(bottom - wing));
  // And each transferred wrinkle sits where the same wrinkle of the transformed reference does.
  for (const char* id : {"forehead_1", "nasolabial_l", "nasolabial_r"}) {
    const glm::dvec3 expected = t.apply(wrinkleMid(referenceMask(), id));
    EXPECT_LT(glm::length(wrinkleMid(r->mask, id) - expected), 4.0) << id;
  }
}

TEST(TransferMask, OntoAStretchedRotatedMovedCopy) {
  checkTransfer(testTransform(), 3);
}

TEST(TransferMask, OntoADifferentlyTriangulatedCopy) {
  checkTransfer(testTransform(), 5);
}

TEST(TransferMask, MissingLandmarksAreListed) {
  const Transform t = testTransform();
  Landmarks lm = newLandmarks(t);
  for (size_t i = 0; i < lm.size(); ++i)
    if (lm.ids[i] == "chin") {
      lm.ids.erase(lm.ids.begin() + long(i));
      lm.positions.erase(lm.positions.begin() + long(i));
    }
  Expected<TransferResult> r = transferMask(referenceMask(), newFace(t, 2), lm);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("missing required landmarks: chin"), std::string::npos)
      << r.error().message;
}

TEST(TransferMask, LandmarkOffTheSurfaceIsNamed) {
  const Transform t = testTransform();
  Landmarks lm = newLandmarks(t);
  for (size_t i = 0; i < lm.size(); ++i)
    if (lm.ids[i] == "nose_tip") lm.positions[i] += 50.0 * glm::normalize(t.linear[2]);
  Expected<TransferResult> r = transferMask(referenceMask(), newFace(t, 2), lm);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/landmarks/nose_tip: is 5"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("mm from the face surface"), std::string::npos);
}

TEST(TransferMask, DegenerateLandmarksAreErrors) {
  const Transform t = testTransform();
  Landmarks lm = newLandmarks(t);
  for (glm::dvec3& p : lm.positions) p = lm.positions[0];
  Expected<TransferResult> r = transferMask(referenceMask(), newFace(t, 2), lm);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("degenerate"), std::string::npos) << r.error().message;
}

TEST(TransferMask, BadFaceIsAnError) {
  TriMesh face;
  Expected<TransferResult> r = transferMask(referenceMask(), face, newLandmarks(testTransform()));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("face", 0), 0u) << r.error().message;
}

}  // namespace
}  // namespace mimic
