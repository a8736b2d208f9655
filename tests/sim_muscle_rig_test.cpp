#include "mimic/sim/muscle_rig.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/sim/spring_solver.h"

namespace mimic {
namespace {

// A coarse default face keeps these field-level tests fast; the fields are defined in (u, v),
// so they do not depend on the density.
const MaskMesh& face() {
  static const MaskMesh m = [] {
    TessellationOptions t;
    t.samplesPerPatch = 2;
    t.wrinkleRefinement = 1;
    return *tessellateMask(referenceMask(), t);
  }();
  return m;
}

const MuscleRig& rig() {
  static const MuscleRig r = *MuscleRig::create(face(), referenceMask());
  return r;
}

std::vector<double> single(const std::string& id, double amount = 1.0) {
  std::vector<double> a(rig().actionCount(), 0.0);
  a[*rig().find(id)] = amount;
  return a;
}

TEST(MuscleRig, TheReferenceMaskDefinesThePapers28ActionsOver14MuscleParts) {
  EXPECT_EQ(rig().actionCount(), 28u);
  std::set<std::string> muscles, types;
  for (const FacialAction& a : rig().actions()) {
    muscles.insert(a.muscle);
    for (const ForceField& f : a.fields) types.insert(toString(f.type));
  }
  // 13 anatomical muscles; orbicularis oculi has two actions (orbital, palpebral).
  EXPECT_EQ(muscles.size(), 13u);
  EXPECT_EQ(types.size(), 8u);
  for (const char* id : {"frontalis_inner_l", "zygomatic_major_r", "jaw_open", "mentalis",
                         "orbicularis_oculi_palpebral_l", "orbicularis_oris_pucker"})
    EXPECT_TRUE(rig().find(id).has_value()) << id;
  EXPECT_EQ(rig().action(*rig().find("zygomatic_major_l")).facs, "AU12");
  EXPECT_EQ(rig().action(*rig().find("jaw_open")).facs, "AU26");
}

TEST(MuscleRig, ZeroAmplitudesGiveExactlyZeroForce) {
  std::vector<glm::vec3> f;
  rig().forces(std::vector<double>(rig().actionCount(), 0.0), f);
  ASSERT_EQ(f.size(), face().mesh.vertexCount());
  for (const glm::vec3& v : f) ASSERT_EQ(v, glm::vec3(0.0f));
}

TEST(MuscleRig, LinearFieldsScaleWithAmplitudeAndClampAboveTheMaximum) {
  std::vector<glm::vec3> one, half, over, nan;
  rig().forces(single("zygomatic_major_l", 1.0), one);
  rig().forces(single("zygomatic_major_l", 0.5), half);
  rig().forces(single("zygomatic_major_l", 50.0), over);
  rig().forces(single("zygomatic_major_l", std::nan("")), nan);
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_NEAR(half[i].x, 0.5f * one[i].x, 1e-4f);
    EXPECT_NEAR(over[i].y, float(kMaxActionAmplitude) * one[i].y, 1e-3f);
    EXPECT_EQ(nan[i], glm::vec3(0.0f));
  }
}

TEST(MuscleRig, FieldsAreLocalAndFollowTheirZones) {
  // Every field acts around its zone: blurred by kFieldSmoothing, so some of it spills over
  // the zone's border (more for a small zone), but it stays centred on the zone.
  for (size_t a = 0; a < rig().actionCount(); ++a) {
    const ActionInfluence& inf = rig().influence(a);
    if (!inf.jaws.empty()) continue;
    const std::string& id = rig().action(a).id;
    EXPECT_FALSE(inf.vertices.empty()) << id;
    EXPECT_LT(inf.vertices.size(), face().mesh.vertexCount() / 3) << id;
    double inside = 0.0, total = 0.0;
    glm::dvec2 centroid(0.0);
    for (size_t k = 0; k < inf.vertices.size(); ++k) {
      const glm::dvec2 uv(face().mesh.uvs[inf.vertices[k]]);
      double w = 0.0;
      for (const ForceField& f : rig().action(a).fields) w = std::max(w, zoneWeight(f.zone, uv));
      const double len = glm::length(inf.forces[k]);
      total += len;
      centroid += len * uv;
      if (w > 0.0) inside += len;
    }
    EXPECT_GT(inside, 0.35 * total) << id;
    if (rig().action(a).fields.size() == 1) {
      const MaskZone& z = rig().action(a).fields[0].zone;
      const glm::dvec2 q = (centroid / total - z.centre) / z.radii;
      EXPECT_LT(glm::length(q), 0.6) << id;
    }
  }
}

TEST(MuscleRig, ForcesGoWithTheSkinsAreaNotTheMeshDensity) {
  // The same field on a mesh twice as fine in each direction: four times the nodes, each
  // with a quarter of the force, so the skin is pulled as hard (the total force is the same).
  TessellationOptions fine;
  fine.samplesPerPatch = 4;  // face() has 2
  fine.wrinkleRefinement = 1;
  const MaskMesh fineFace = *tessellateMask(referenceMask(), fine);
  const MuscleRig fineRig = *MuscleRig::create(fineFace, referenceMask());
  for (const char* id : {"zygomatic_major_l", "frontalis_inner_r", "corrugator_l"}) {
    const auto totalForce = [&](const MuscleRig& r) {
      glm::dvec3 sum(0.0);
      for (const glm::vec3& f : r.influence(*r.find(id)).forces) sum += glm::dvec3(f);
      return sum;
    };
    const glm::dvec3 coarse = totalForce(rig()), dense = totalForce(fineRig);
    EXPECT_LT(glm::length(dense - coarse), 0.05 * glm::length(coarse)) << id;
    EXPECT_GT(fineRig.influence(*fineRig.find(id)).vertices.size(),
              3 * rig().influence(*rig().find(id)).vertices.size())
        << id;
  }
}

// Tangential fields push along the skin, never into it.
TEST(MuscleRig, LinearSheetAndSphincterForcesLieInTheTangentPlane) {
  for (const char* id : {"zygomatic_major_l", "frontalis_inner_r", "orbicularis_oris_tighten",
                         "corrugator_l", "nasalis_r"}) {
    const ActionInfluence& inf = rig().influence(*rig().find(id));
    for (size_t k = 0; k < inf.vertices.size(); ++k) {
      const glm::vec3 n = glm::normalize(face().mesh.normals[inf.vertices[k]]);
      const float len = glm::length(inf.forces[k]);
      if (len > 0) ASSERT_LT(std::abs(glm::dot(inf.forces[k], n)), 1e-3f * len + 1e-4f) << id;
    }
  }
}

// The linear muscle's force points from the node toward the origin (projected on the skin).
TEST(MuscleRig, LinearMusclePullsTowardItsOrigin) {
  const size_t a = *rig().find("zygomatic_major_l");
  const ForceField& f = rig().action(a).fields[0];
  const glm::dvec3 o = referenceMask().surface().position(f.origin.x, f.origin.y);
  const ActionInfluence& inf = rig().influence(a);
  for (size_t k = 0; k < inf.vertices.size(); ++k) {
    const glm::dvec3 p(face().mesh.positions[inf.vertices[k]]);
    EXPECT_GT(glm::dot(glm::dvec3(inf.forces[k]), o - p), 0.0);
  }
}

TEST(MuscleRig, JawOpeningRotatesTheChinDownAndBack) {
  std::vector<glm::vec3> f;
  rig().forces(single("jaw_open"), f);
  const PointVertex* chin = nullptr;
  for (const PointVertex& p : face().points)
    if (p.id == "chin") chin = &p;
  ASSERT_NE(chin, nullptr);
  // Below the mouth opening the jaw drives the skin with the rest feedback's anisotropy (20
  // along the surface, 400 more along the normal: SpringSolverOptions), so the displacement
  // it alone would give against that feedback is the direction to check: down and back.
  const SpringSolverOptions s;
  const glm::dvec3 n = glm::normalize(glm::dvec3(face().mesh.normals[chin->vertex]));
  const glm::dvec3 force(f[chin->vertex]);
  const double kr = s.restStiffness, kn = s.restNormalStiffness;
  const glm::dvec3 d = force / kr - (kn / (kr * (kr + kn))) * glm::dot(n, force) * n;
  EXPECT_LT(d.y, -5.0);
  EXPECT_LT(d.z, -5.0);  // the chin swings back toward the neck
  // Not linear in the amplitude: a rotation.
  std::vector<glm::vec3> f2;
  rig().forces(single("jaw_open", 2.0), f2);
  EXPECT_NE(f2[chin->vertex].z, 2.0f * f[chin->vertex].z);
}

TEST(MuscleRig, TheJawStepsAcrossTheMouthOpening) {
  // Between the corners the lower lip rides on the jaw and the upper lip stays: the jaw's
  // weight steps from 0 to 1 across the slit, and only below it is the skin's anchor carried.
  const MaskMesh& m = face();
  ASSERT_TRUE(m.mouth.has_value());
  const ActionInfluence::Jaw& j = rig().influence(*rig().find("jaw_open")).jaws.at(0);
  const auto weightOf = [&](uint32_t v) {
    for (size_t k = 0; k < j.vertices.size(); ++k)
      if (j.vertices[k] == v) return std::pair(double(j.weights[k]), double(j.normalStiffness[k]));
    return std::pair(0.0, 0.0);
  };
  const int centre = (m.mouth->firstColumn + m.mouth->lastColumn) / 2;
  for (int c = centre - 1; c <= centre + 1; ++c) {
    const auto [upperW, upperN] = weightOf(m.vertex(c, m.mouth->row));
    const auto [lowerW, lowerN] = weightOf(m.vertex(c, m.mouth->row - 1));
    EXPECT_LT(upperW, 0.01) << c;
    EXPECT_EQ(upperN, 0.0) << c;
    EXPECT_GT(lowerW, 0.9) << c;
    EXPECT_NEAR(lowerN, 20.0 * j.stiffness * lowerW, 1e-3 * j.stiffness) << c;
  }
  // Far beyond the corners, on the cheek, no anchor is carried.
  EXPECT_EQ(weightOf(m.vertex(m.mouth->firstColumn / 2, m.mouth->row - 4)).second, 0.0);
}

TEST(MuscleRig, ExpressionsResolveToActionAmplitudes) {
  Expected<std::vector<double>> s = rig().expressionAmplitudes("surprise");
  ASSERT_TRUE(s.ok());
  EXPECT_GT((*s)[*rig().find("frontalis_inner_l")], 0.5);
  EXPECT_EQ((*s)[*rig().find("zygomatic_major_l")], 0.0);
  for (const char* e :
       {"neutral", "disgust", "surprise", "happiness_1", "happiness_2", "scepticism", "really"})
    EXPECT_TRUE(rig().expressionAmplitudes(e).ok()) << e;
  Expected<std::vector<double>> bad = rig().expressionAmplitudes("grumpy");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("surprise"), std::string::npos);
}

TEST(MuscleRig, MaskWithoutActionsIsAnError) {
  WrinkleMask m = referenceMask();
  m.actions.clear();
  m.expressions.clear();
  for (Wrinkle& w : m.wrinkles) w.actions.clear();
  Expected<MuscleRig> r = MuscleRig::create(face(), m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no facial actions"), std::string::npos);
}

TEST(MuscleRig, SkinZonesSoftenEyelidsAndStiffenTheNose) {
  const std::vector<float> s = skinStiffnessScale(face(), referenceMask());
  const auto at = [&](const std::string& id) {
    for (const PointVertex& p : face().points)
      if (p.id == id) return s[p.vertex];
    return -1.0f;
  };
  EXPECT_GT(at("nose_tip"), 1.5f);
  EXPECT_FLOAT_EQ(at("forehead_top"), 1.0f);
  // The softest skin is around the eyes.
  const size_t eyelid = *rig().find("orbicularis_oculi_palpebral_l");
  const glm::dvec2 c = rig().action(eyelid).fields[0].zone.centre;
  float nearEye = 10.0f;
  for (size_t i = 0; i < s.size(); ++i)
    if (glm::length(glm::dvec2(face().mesh.uvs[i]) - c) < 0.5) nearEye = std::min(nearEye, s[i]);
  EXPECT_LT(nearEye, 0.5f);
}

}  // namespace
}  // namespace mimic
