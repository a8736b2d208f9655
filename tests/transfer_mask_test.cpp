// Mask transfer (section 3.2): onto a face made from the reference mask itself, stretched,
// rotated, moved and re-triangulated, whose exact characteristic points are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/transfer/mask_transfer.h"
#include "transfer_faces.h"

namespace mimic {
namespace {

using testing_faces::FaceTransform;

FaceTransform testTransform() {
  return testing_faces::stretchedRotatedMoved();
}

TriMesh newFace(const FaceTransform& t, int samplesPerPatch) {
  return testing_faces::tessellatedFace(t, samplesPerPatch);
}

Landmarks newLandmarks(const FaceTransform& t) {
  return testing_faces::transformedLandmarks(t);
}

// The middle sample of wrinklePolyline (8 samples a segment) and its (u, v).
glm::dvec3 wrinkleMid(const WrinkleMask& mask, const std::string& id) {
  const std::vector<glm::dvec3> line = wrinklePolyline(mask, *mask.findWrinkle(id));
  return line[line.size() / 2];
}
glm::dvec2 wrinkleMidUv(const Wrinkle& w) {
  const glm::dvec2 a = wrinkleStartUv(w), b = wrinkleEndUv(w);
  const size_t samples = size_t(8 * (w.to - w.from) + 1);
  return a + (b - a) * (double(samples / 2) / double(samples - 1));
}

// `expectedAt` maps a point of the reference mask surface, given by its (u, v), to where it
// lies on the new face.
template <class ExpectedAt>
void checkTransfer(const TriMesh& face, const Landmarks& lm, const FaceTransform& t,
                   const std::string& what, ExpectedAt expectedAt) {
  Expected<TransferResult> r = transferMask(referenceMask(), face, lm);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const TransferReport& rep = r->report;
  std::cout << what << " (" << face.vertexCount() << " vertices): max landmark residual "
            << rep.maxLandmarkResidual << " mm, wrinkle distance mean " << rep.meanWrinkleDistance
            << " max " << rep.maxWrinkleDistance << " mm, ray fraction " << rep.rayFraction
            << ", iterations " << rep.relaxation.iterations << ", energy "
            << rep.relaxation.initialEnergy << " -> " << rep.relaxation.finalEnergy << ", "
            << rep.seconds << " s\n";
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
    const glm::dvec3 expected = expectedAt(wrinkleMidUv(*referenceMask().findWrinkle(id)));
    EXPECT_LT(glm::length(wrinkleMid(r->mask, id) - expected), 4.0) << id;
  }
}

void checkTransfer(const FaceTransform& t, int samplesPerPatch) {
  checkTransfer(newFace(t, samplesPerPatch), newLandmarks(t), t,
                "samplesPerPatch " + std::to_string(samplesPerPatch), [&](const glm::dvec2& uv) {
                  return t.apply(referenceMask().surface().position(uv.x, uv.y));
                });
}

TEST(TransferMask, OntoAStretchedRotatedMovedCopy) {
  checkTransfer(testTransform(), 3);
}

TEST(TransferMask, OntoADifferentlyTriangulatedCopy) {
  checkTransfer(testTransform(), 5);
}

TEST(TransferMask, OntoAnIrregularSwollenBroadFace) {
  // ~13,000 vertices: another density, jittered samples, random diagonals, swollen cheeks.
  const FaceTransform t = testing_faces::broadTurned();
  const testing_faces::IrregularFaceOptions o;
  checkTransfer(testing_faces::irregularFace(t, o), testing_faces::irregularFaceLandmarks(t, o), t,
                "irregular swollen broad face", [&](const glm::dvec2& uv) {
                  return t.apply(testing_faces::swollenPoint(referenceMask(), o, uv.x, uv.y));
                });
}

TEST(TransferMask, OntoAFaceWithOpenEyes) {
  // Scans often leave the eyes open: holes whose rims carry the eye-corner landmarks. Rays
  // through a hole miss; the mask must span it without pulling the corners off their landmarks.
  const FaceTransform t = testTransform();
  TriMesh face = newFace(t, 3);
  const Landmarks lm = newLandmarks(t);
  std::vector<std::array<uint32_t, 3>> kept;
  for (const auto& tri : face.triangles) {
    bool inEye = false;
    for (const char* side : {"_l", "_r"}) {
      const glm::dvec3 a = *lm.find(std::string("eye_inner") + side);
      const glm::dvec3 b = *lm.find(std::string("eye_outer") + side);
      const glm::dvec3 c = glm::dvec3(face.positions[tri[0]]);
      // Inside the ellipse with foci near the corners: the eye opening.
      inEye |= glm::length(c - a) + glm::length(c - b) < 0.97 * glm::length(b - a) + 6.0;
    }
    if (!inEye) kept.push_back(tri);
  }
  ASSERT_LT(kept.size(), face.triangles.size() - 50);
  face.triangles = kept;
  Expected<TransferResult> r = transferMask(referenceMask(), face, lm);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r->report.projectedByFallback, r->report.projectedByRay / 50);  // the holes' share
  EXPECT_LT(r->report.maxChartResidual, TransferOptions{}.correctionTolerance);
  // On the rims the mask spans the hole where the face curved into the eye: the corners sit
  // up to ~2.4 mm off in depth (their (s, h) are within the tolerance above); the rest as
  // without holes.
  for (const LandmarkResidual& l : r->report.landmarks)
    EXPECT_LT(l.distance, l.id.rfind("eye_", 0) == 0 ? 3.0 : 0.5) << l.id;
  std::cout << "open eyes: " << r->report.projectedByFallback << " control points filled, max "
            << "landmark residual " << r->report.maxLandmarkResidual << " mm\n";
}

TEST(TransferMask, RerunWithUnchangedLandmarksIsAtRestAtOnce) {
  const FaceTransform t = testTransform();
  const TriMesh face = newFace(t, 2);
  const Landmarks lm = newLandmarks(t);
  Expected<TransferResult> first = transferMask(referenceMask(), face, lm);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_GT(first->report.firstPassIterations, 100);
  EXPECT_LT(first->report.maxChartResidual, TransferOptions{}.correctionTolerance);
  // Through the file format, as `mimic transfer --scene` does.
  Expected<TransferState> state =
      parseTransferState(serializeTransferState(first->state), "state.json");
  ASSERT_TRUE(state.ok()) << state.error().message;
  Expected<TransferResult> again = transferMask(referenceMask(), face, lm, {}, &*state);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_TRUE(again->report.restarted);
  EXPECT_EQ(again->report.relaxation.iterations, 0);
  EXPECT_EQ(again->report.correctionPasses, 0);
  double moved = 0.0;
  for (size_t k = 0; k < first->mask.grid.points.size(); ++k)
    moved = std::max(moved, glm::length(again->mask.grid.points[k] - first->mask.grid.points[k]));
  EXPECT_LT(moved, 1e-9);
  EXPECT_NEAR(again->report.maxLandmarkResidual, first->report.maxLandmarkResidual, 1e-9);
}

TEST(TransferMask, RerunWithAMovedLandmarkMovesItsPoint) {
  const FaceTransform t = testTransform();
  const TriMesh face = newFace(t, 2);
  Landmarks lm = newLandmarks(t);
  Expected<TransferResult> first = transferMask(referenceMask(), face, lm);
  ASSERT_TRUE(first.ok()) << first.error().message;
  // Slide mouth_corner_l 4 mm along the face toward the subject's left (u), on the surface.
  const WrinkleMask& ref = referenceMask();
  const glm::dvec2 uv = ref.findPoint("mouth_corner_l")->uv;
  const glm::dvec3 du = ref.surface().evaluate(uv.x, uv.y).du;
  const double step = 4.0 / glm::length(t.linear * du);
  glm::dvec3 moved(0.0);
  for (size_t i = 0; i < lm.size(); ++i)
    if (lm.ids[i] == "mouth_corner_l")
      lm.positions[i] = moved = t.apply(ref.surface().position(uv.x + step, uv.y));
  const glm::dvec3 before = pointPosition(first->mask, *first->mask.findPoint("mouth_corner_l"));
  EXPECT_GT(glm::length(before - moved), 3.0);
  Expected<TransferResult> again = transferMask(ref, face, lm, {}, &first->state);
  ASSERT_TRUE(again.ok()) << again.error().message;
  const glm::dvec3 after = pointPosition(again->mask, *again->mask.findPoint("mouth_corner_l"));
  EXPECT_LT(glm::length(after - moved), 0.5);
  EXPECT_GT(again->report.relaxation.iterations, 0);
  EXPECT_LT(again->report.maxLandmarkResidual, 1.0);
  // Far from the moved point the mask stays put: the forehead does not follow the mouth.
  const glm::dvec3 brow0 = wrinkleMid(first->mask, "forehead_1");
  EXPECT_LT(glm::length(wrinkleMid(again->mask, "forehead_1") - brow0), 0.3);
  std::cout << "rerun after moving mouth_corner_l: " << again->report.relaxation.iterations
            << " iterations (first run " << first->report.relaxation.iterations << ")\n";
}

TEST(TransferMask, StateFromAnotherMaskIsRefused) {
  const FaceTransform t = testTransform();
  TransferState st;
  st.faceChart = *makeCylinderChart({{0, 0, 0}, {0, 1, 0}, 80.0}, {0, 0, 1});
  st.nodes.assign(10, glm::dvec2(0.0));
  Expected<TransferResult> r =
      transferMask(referenceMask(), newFace(t, 2), newLandmarks(t), {}, &st);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("10 nodes"), std::string::npos) << r.error().message;
  EXPECT_FALSE(
      parseTransferState("{\"format\": \"mimic-transfer-state\", \"version\": 2}", "s.json"));
  Expected<TransferState> bad = parseTransferState(
      R"({"format": "mimic-transfer-state", "version": 1, "chart": {"origin": [0, 0, 0],
          "axis": [0, 1, 0], "radius": 80, "front": [0, 0, 1]}, "nodes": [[0, "x"]],
          "corrections": {}})",
      "s.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("/nodes/0"), std::string::npos) << bad.error().message;
}

TEST(TransferMask, SwappedLeftAndRightAreRefused) {
  const FaceTransform t = testTransform();
  Landmarks lm = newLandmarks(t);
  for (std::string& id : lm.ids) {
    if (id.size() > 2 && id.compare(id.size() - 2, 2, "_l") == 0)
      id.back() = 'r';
    else if (id.size() > 2 && id.compare(id.size() - 2, 2, "_r") == 0)
      id.back() = 'l';
  }
  Expected<TransferResult> r = transferMask(referenceMask(), newFace(t, 2), lm);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("left and right are swapped"), std::string::npos)
      << r.error().message;
}

TEST(TransferMask, LandmarksOnAPlaneOrABallAreNotAFace) {
  // A plane through the landmarks, and a head-sized ball: the landmarks lie on the surface,
  // every earlier check passes, and a mask would be "transferred" without this one.
  Expected<TransferResult> flat = transferMask(referenceMask(), testing_faces::planeMesh(90.0),
                                               testing_faces::landmarksOnPlane(90.0));
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.error().message.find("not a face: nose_tip does not stand out"), std::string::npos)
      << flat.error().message;
  const glm::dvec3 centre(0.0, -20.0, 40.0);
  Expected<TransferResult> ball =
      transferMask(referenceMask(), testing_faces::sphereMesh(centre, 80.0),
                   testing_faces::landmarksOnSphere(centre, 80.0));
  ASSERT_FALSE(ball.ok());
  EXPECT_NE(ball.error().message.find("not a face: nose_tip stands "), std::string::npos)
      << ball.error().message;
  // The test passes the reference itself (0.36 of the eyes' width).
  TransferOptions loose;
  loose.minNoseProminence = 0.36;
  EXPECT_TRUE(transferMask(referenceMask(), newFace({}, 2), newLandmarks({}), loose).ok());
  loose.minNoseProminence = 0.37;
  Expected<TransferResult> strict =
      transferMask(referenceMask(), newFace({}, 2), newLandmarks({}), loose);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().message.find("not a face"), std::string::npos);
}

TEST(TransferMask, MissingLandmarksAreListed) {
  const FaceTransform t = testTransform();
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
  const FaceTransform t = testTransform();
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
  const FaceTransform t = testTransform();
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
