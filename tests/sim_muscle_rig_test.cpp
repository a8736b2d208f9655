#include "mimic/sim/muscle_rig.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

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
  // Every field acts around its zone (a linear muscle's swept toward its origin): blurred by
  // kFieldSmoothing, so some of it spills over the zone's border (more for a small zone), but
  // it stays centred on the zone.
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
      for (const ForceField& f : rig().action(a).fields) w = std::max(w, fieldZoneWeight(f, uv));
      const double len = glm::length(inf.forces[k]);
      total += len;
      centroid += len * uv;
      if (w > 0.0) inside += len;
    }
    EXPECT_GT(inside, 0.35 * total) << id;
    if (rig().action(a).fields.size() == 1) {
      // Distance (in zone radii) from the centroid to the zone's centre, or to the segment the
      // centre is swept along.
      const ForceField& f = rig().action(a).fields[0];
      const MaskZone& z = f.zone;
      const double sweep = f.type == ForceType::Linear ? f.param : 0.0;
      const glm::dvec2 q = (centroid / total - z.centre) / z.radii;
      const glm::dvec2 d = sweep * (f.origin - z.centre) / z.radii;
      const double h = sweep > 0.0 ? std::clamp(glm::dot(q, d) / glm::dot(d, d), 0.0, 1.0) : 0.0;
      EXPECT_LT(glm::length(q - h * d), 0.6) << id;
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
      if (len > 0) {
        ASSERT_LT(std::abs(glm::dot(inf.forces[k], n)), 1e-3f * len + 1e-4f) << id;
      }
    }
  }
}

// The linear muscle's force points from the node toward the origin (projected on the skin).
// Behind the origin (the bone) the formula gives nothing; only the blur's tail of the pull just
// ahead of it reaches there. For zygomatic major, whose pull falls linearly to zero at the
// origin over the muscle's length L (55 mm), that tail is about sigma / (sqrt(2 pi) L), 4 % of
// the peak for the 6 mm blur.
TEST(MuscleRig, LinearMusclePullsTowardItsOrigin) {
  const size_t a = *rig().find("zygomatic_major_l");
  const ForceField& f = rig().action(a).fields[0];
  const glm::dvec3 o = referenceMask().surface().position(f.origin.x, f.origin.y);
  const glm::dvec3 i = referenceMask().surface().position(f.insertion.x, f.insertion.y);
  const ActionInfluence& inf = rig().influence(a);
  double peak = 0.0, behind = 0.0;
  for (const glm::vec3& force : inf.forces) peak = std::max(peak, double(glm::length(force)));
  for (size_t k = 0; k < inf.vertices.size(); ++k) {
    const glm::dvec3 p(face().mesh.positions[inf.vertices[k]]), force(inf.forces[k]);
    if (glm::dot(p - o, i - o) > 0.0) {
      EXPECT_GT(glm::dot(force, o - p), 0.0);
    } else {
      behind = std::max(behind, glm::length(force));
    }
  }
  EXPECT_LT(behind, 0.05 * peak);
}

// The line field (nasalis) contracts the skin uniformly toward its line: each node is drawn in
// by the same fraction of its distance, full strength at the zone centre's distance. Checked on
// the field as authored (no blur) against the distances computed here.
TEST(MuscleRig, TheLineFieldPullsInProportionToTheDistanceFromTheLine) {
  MuscleRigOptions raw;
  raw.fieldSmoothing = 0.0;
  const MuscleRig unblurred = *MuscleRig::create(face(), referenceMask(), raw);
  const size_t a = *unblurred.find("nasalis_l");
  const ForceField& f = unblurred.action(a).fields[0];
  ASSERT_EQ(f.type, ForceType::Line);
  const CardinalSurface surface = referenceMask().surface();
  const glm::dvec3 o = surface.position(f.origin.x, f.origin.y);
  const glm::dvec3 axis = glm::normalize(surface.position(f.insertion.x, f.insertion.y) - o);
  const auto distance = [&](const glm::dvec3& p) {
    return glm::length(p - o - glm::dot(p - o, axis) * axis);
  };
  const double reach = distance(surface.position(f.zone.centre.x, f.zone.centre.y));
  EXPECT_GT(reach, 5.0);  // the zone lies on the side of the nose, off the line
  std::vector<double> area(face().mesh.vertexCount(), 0.0);
  for (const auto& t : face().mesh.triangles) {
    const glm::dvec3 p0(face().mesh.positions[t[0]]), p1(face().mesh.positions[t[1]]),
        p2(face().mesh.positions[t[2]]);
    for (uint32_t v : t) area[v] += glm::length(glm::cross(p1 - p0, p2 - p0)) / 6.0;
  }
  const ActionInfluence& inf = unblurred.influence(a);
  int checked = 0;
  for (size_t k = 0; k < inf.vertices.size(); ++k) {
    const uint32_t v = inf.vertices[k];
    const double w = zoneWeight(f.zone, glm::dvec2(face().mesh.uvs[v]));
    const double d = distance(glm::dvec3(face().mesh.positions[v]));
    const double expected = f.strength * w * (d / reach) * area[v] / kFieldReferenceArea;
    EXPECT_NEAR(glm::length(inf.forces[k]), expected, 1e-3 * f.strength) << v;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

// Zygomatic major's zone is swept to its origin: the pull falls linearly along the muscle, so
// the skin is compressed evenly from the mouth corner to the zygoma, not just lateral of the
// corner. Along the fibre the weight is 1 at the insertion, 0 at the origin, linear between.
TEST(MuscleRig, ASweptLinearZoneFallsLinearlyFromTheInsertionToTheOrigin) {
  const ForceField& f = referenceMask().findAction("zygomatic_major_l")->fields[0];
  ASSERT_EQ(f.type, ForceType::Linear);
  ASSERT_EQ(f.param, 1.0);
  const glm::dvec2 c = f.zone.centre, o = f.origin;
  for (const double t : {0.0, 0.2, 0.5, 0.8, 1.0})
    EXPECT_NEAR(fieldZoneWeight(f, c + t * (o - c)), 1.0 - t, 1e-9) << t;
  // Across the fibre (in zone radii) it falls off as the zone does from its centre, here at
  // half the ramp: the zone's inner plateau, its smoothstep, nothing past its border.
  const glm::dvec2 d = (o - c) / f.zone.radii;
  const glm::dvec2 across = glm::dvec2(-d.y, d.x) / glm::length(d);
  for (const double r : {0.1, 0.5, 0.8, 1.2}) {
    const glm::dvec2 offset = r * across * f.zone.radii;
    EXPECT_NEAR(fieldZoneWeight(f, c + 0.5 * (o - c) + offset),
                0.5 * zoneWeight(f.zone, c + offset), 1e-9)
        << r;
  }
  EXPECT_EQ(fieldZoneWeight(f, c + 0.5 * (o - c) + 1.2 * across * f.zone.radii), 0.0);
  // With param 0 it is the zone's ellipse itself.
  ForceField plain = f;
  plain.param = 0.0;
  for (const glm::dvec2 uv : {c, c + 0.3 * f.zone.radii, c + glm::dvec2(0.5 * f.zone.radii.x, 0.0)})
    EXPECT_EQ(fieldZoneWeight(plain, uv), zoneWeight(plain.zone, uv));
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
  // Wherever the jaw acts the skin's anchor moves with the bone, so that displacement is the
  // weight times the bone's turn about the opening axis (computed here with glm), and the axis
  // lies below the joints (the condyles' forward glide), so the chin goes more down than back.
  const ActionInfluence::Jaw& j = rig().influence(*rig().find("jaw_open")).jaws.at(0);
  const auto at = std::find(j.vertices.begin(), j.vertices.end(), chin->vertex);
  ASSERT_NE(at, j.vertices.end());
  const double w = j.weights[size_t(at - j.vertices.begin())];
  EXPECT_GT(w, 0.99);
  const glm::dvec3 p(face().mesh.positions[chin->vertex]);
  const glm::dmat3 turn(glm::rotate(glm::dmat4(1.0), j.maxAngle, j.axis));
  EXPECT_NEAR(glm::length(d - w * (turn * (p - j.pivot) + j.pivot - p)), 0.0, 1e-3);
  EXPECT_LT(d.y, d.z);
  // Not linear in the amplitude: a rotation.
  std::vector<glm::vec3> f2;
  rig().forces(single("jaw_open", 2.0), f2);
  EXPECT_NE(f2[chin->vertex].z, 2.0f * f[chin->vertex].z);
}

TEST(MuscleRig, TheJawStepsAcrossTheMouthOpening) {
  // Between the corners the lower lip rides on the jaw and the upper lip stays: the jaw's
  // weight steps from 0 to 1 across the slit, and wherever it acts the skin's anchor moves with
  // the bone (the normal drive is the rest feedback's ratio, 20, times the weight).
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
    EXPECT_NEAR(upperN, 20.0 * j.stiffness * upperW, 1e-3 * j.stiffness) << c;
    EXPECT_GT(lowerW, 0.9) << c;
    EXPECT_NEAR(lowerN, 20.0 * j.stiffness * lowerW, 1e-3 * j.stiffness) << c;
  }
  const auto [cheekW, cheekN] = weightOf(m.vertex(m.mouth->firstColumn / 2, m.mouth->row - 4));
  EXPECT_GT(cheekW, 0.0);
  EXPECT_NEAR(cheekN, 20.0 * j.stiffness * cheekW, 1e-3 * j.stiffness);
  // Behind the rami (the mask's far sides: the ear, the neck) the jaw does not act.
  EXPECT_EQ(weightOf(m.vertex(0, m.mouth->row - 4)).first, 0.0);
  EXPECT_EQ(weightOf(m.vertex(m.columns - 1, 2)).first, 0.0);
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
