#include "mimic/sim/face_rig.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/transfer/mask_transfer.h"
#include "transfer_faces.h"

namespace mimic {
namespace {

FaceRigOptions coarse() {
  FaceRigOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.tessellation.wrinkleRefinement = 1;
  return o;
}

SettleOptions quickSettle() {
  SettleOptions s;
  s.speedTolerance = 0.2;
  s.frameTime = 1.0f / 30.0f;
  return s;
}

// Each action alone at amplitude 1, settled: the displacement of every vertex. Computed once
// for all the tests below.
const std::map<std::string, std::vector<glm::vec3>>& displacements() {
  static const std::map<std::string, std::vector<glm::vec3>> d = [] {
    std::map<std::string, std::vector<glm::vec3>> out;
    FaceRig rig = *FaceRig::create(referenceMask(), coarse());
    const std::vector<glm::vec3>& rest = rig.restMesh().mesh.positions;
    for (const FacialAction& a : rig.muscles().actions()) {
      rig.resetToRest();
      EXPECT_TRUE(rig.setAmplitudes(std::vector<double>(rig.muscles().actionCount(), 0.0)).ok());
      EXPECT_TRUE(rig.setAmplitude(a.id, 1.0).ok());
      const SettleSummary s = rig.settle(quickSettle());
      EXPECT_TRUE(s.converged) << a.id;
      std::vector<glm::vec3> p = rig.positions();
      for (size_t i = 0; i < p.size(); ++i) p[i] -= rest[i];
      out[a.id] = std::move(p);
    }
    return out;
  }();
  return d;
}

const FaceRig& restRig() {
  static const FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  return rig;
}

uint32_t vertexNear(glm::dvec2 uv) {
  const TriMesh& m = restRig().restMesh().mesh;
  uint32_t best = 0;
  double bestD = 1e300;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const double d = glm::length(glm::dvec2(m.uvs[i]) - uv);
    if (d < bestD) bestD = d, best = uint32_t(i);
  }
  return best;
}

glm::dvec2 pointUv(const std::string& id) {
  return referenceMask().findPoint(id)->uv;
}

const ForceField& field(const std::string& action) {
  return referenceMask().findAction(action)->fields[0];
}

glm::vec3 moveAt(const std::string& action, glm::dvec2 uv) {
  return displacements().at(action)[vertexNear(uv)];
}

// The default face: +X is the subject's left, +Y up, +Z forward.
struct Expectation {
  const char* action;
  std::function<glm::dvec2()> where;
  std::function<bool(glm::vec3)> ok;
  const char* what;
};

const float kMin = 0.5f;  // mm: a visible movement

TEST(FaceRig, EveryActionMovesTheFaceTheWayItsMuscleDoes) {
  const auto insertion = [](const char* a) { return [a] { return field(a).insertion; }; };
  const auto centre = [](const char* a) { return [a] { return field(a).zone.centre; }; };
  const auto point = [](const char* p) { return [p] { return pointUv(p); }; };
  const auto offset = [](const char* a, double du, double dv) {
    return [a, du, dv] {
      const MaskZone& z = field(a).zone;
      return z.centre + glm::dvec2(du * z.radii.x, dv * z.radii.y);
    };
  };
  const std::vector<Expectation> table = {
      {"frontalis_inner_l", insertion("frontalis_inner_l"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the inner brow"},
      {"frontalis_outer_l", insertion("frontalis_outer_l"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the outer brow"},
      {"corrugator_l", insertion("corrugator_l"),
       [](glm::vec3 d) { return d.x < -kMin && d.y < 0; }, "draws the brow down and medially"},
      {"procerus", insertion("procerus"), [](glm::vec3 d) { return d.y < -kMin; },
       "pulls the glabella down"},
      {"orbicularis_oculi_orbital_l", offset("orbicularis_oculi_orbital_l", 0.0, -0.6),
       [](glm::vec3 d) { return d.y > kMin; }, "raises the cheek"},
      {"orbicularis_oculi_orbital_l", offset("orbicularis_oculi_orbital_l", 0.6, 0.0),
       [](glm::vec3 d) { return d.x < -kMin; }, "pulls the crow's feet skin toward the eye"},
      {"orbicularis_oculi_palpebral_l", offset("orbicularis_oculi_palpebral_l", 0.0, 0.5),
       [](glm::vec3 d) { return d.y < -kMin; }, "lowers the upper lid"},
      {"nasalis_l", centre("nasalis_l"), [](glm::vec3 d) { return d.x < -kMin; },
       "compresses the side of the nose toward the midline"},
      {"levator_labii_alaeque_l", point("nose_wing_l"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the nose wing"},
      {"levator_labii_l", insertion("levator_labii_l"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the upper lip"},
      {"zygomatic_minor_l", insertion("zygomatic_minor_l"),
       [](glm::vec3 d) { return d.y > kMin && d.x > 0; }, "draws the upper lip up and out"},
      {"zygomatic_major_l", point("mouth_corner_l"),
       [](glm::vec3 d) { return d.y > kMin && d.x > kMin; },
       "pulls the mouth corner up and outward"},
      {"levator_anguli_oris_l", point("mouth_corner_l"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the mouth corner"},
      {"mentalis", insertion("mentalis"), [](glm::vec3 d) { return d.y > kMin; },
       "raises the chin boss"},
      {"orbicularis_oris_pucker", point("upper_lip_mid"), [](glm::vec3 d) { return d.z > kMin; },
       "pushes the lips forward"},
      {"orbicularis_oris_pucker", point("mouth_corner_l"), [](glm::vec3 d) { return d.x < -kMin; },
       "draws the mouth corners in"},
      {"orbicularis_oris_tighten", point("mouth_corner_l"), [](glm::vec3 d) { return d.x < -kMin; },
       "narrows the mouth"},
      {"jaw_open", point("chin"), [](glm::vec3 d) { return d.y < -3.0f; }, "lowers the chin"},
      {"jaw_open", point("lower_lip_mid"), [](glm::vec3 d) { return d.y < -2.0f; },
       "lowers the lower lip"},
      {"jaw_clench", centre("jaw_clench"), [](glm::vec3 d) { return d.x > kMin; },
       "bulges the masseter outward"},
  };
  for (const Expectation& e : table) {
    const glm::vec3 d = moveAt(e.action, e.where());
    EXPECT_TRUE(e.ok(d)) << e.action << " " << e.what << ": moved (" << d.x << ", " << d.y << ", "
                         << d.z << ") mm";
  }
  // Opening the jaw leaves the upper lip nearly where it was.
  const glm::vec3 chin = moveAt("jaw_open", pointUv("chin"));
  const glm::vec3 upper = moveAt("jaw_open", pointUv("upper_lip_mid"));
  EXPECT_LT(glm::length(upper), 0.35f * glm::length(chin));
}

TEST(FaceRig, EveryActionMovesSomethingVisibly) {
  for (const auto& [id, d] : displacements()) {
    float maxMove = 0.0f;
    for (const glm::vec3& v : d) maxMove = std::max(maxMove, glm::length(v));
    EXPECT_GT(maxMove, 1.0f) << id;
    // jaw_open's chin moves 22 mm: below the mouth opening the skin rides on the mandible.
    EXPECT_LT(maxMove, 30.0f) << id;
  }
}

// Mirror of vertex (c, r) is (columns - 1 - c, r): the tessellation is mirror-symmetric.
uint32_t mirrorVertex(uint32_t v) {
  const MaskMesh& m = restRig().restMesh();
  const int c = int(v) % m.columns, r = int(v) / m.columns;
  return m.vertex(m.columns - 1 - c, r);
}

glm::vec3 mirrored(glm::vec3 d) {
  return {-d.x, d.y, d.z};
}

double mirrorError(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  double err = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    err = std::max(err, double(glm::length(mirrored(a[i]) - b[mirrorVertex(uint32_t(i))])));
  return err;
}

TEST(FaceRig, LeftActionsAreTheMirrorImagesOfRightActions) {
  int pairs = 0;
  for (const auto& [id, d] : displacements()) {
    if (id.size() < 2 || id.substr(id.size() - 2) != "_l") continue;
    const std::string right = id.substr(0, id.size() - 2) + "_r";
    ASSERT_TRUE(displacements().count(right)) << right;
    EXPECT_LT(mirrorError(d, displacements().at(right)), 0.02) << id;
    ++pairs;
  }
  EXPECT_EQ(pairs, 11);
}

TEST(FaceRig, MidlineActionsAreSymmetric) {
  for (const char* id : {"procerus", "mentalis", "orbicularis_oris_pucker",
                         "orbicularis_oris_tighten", "jaw_open", "jaw_clench"})
    EXPECT_LT(mirrorError(displacements().at(id), displacements().at(id)), 0.02) << id;
}

TEST(FaceRig, ALeftActionBarelyMovesTheRightSide) {
  const TriMesh& m = restRig().restMesh().mesh;
  for (const auto& [id, d] : displacements()) {
    if (id.substr(id.size() - 2) != "_l") continue;
    float near = 0.0f, far = 0.0f;
    for (size_t i = 0; i < d.size(); ++i) {
      const float len = glm::length(d[i]);
      if (m.positions[i].x > 0.0f) near = std::max(near, len);
      if (m.positions[i].x < -20.0f) far = std::max(far, len);
    }
    // The upper lip is one band of muscle with a free edge at the mouth opening: lifting its
    // left part (levator labii) lifts its right end by 0.47 mm for 4.26 mm on the left.
    EXPECT_LT(far, 0.12f * near) << id;
  }
}

TEST(FaceRig, ZeroForcesLeaveTheFaceExactlyAtRest) {
  FaceRig coarseRig = *FaceRig::create(referenceMask(), coarse());
  for (int f = 0; f < 20; ++f) coarseRig.advance(1.0f / 30.0f);
  const std::vector<glm::vec3> p = coarseRig.positions();
  for (size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p[i], coarseRig.restMesh().mesh.positions[i]);
  // And after an action is released, the rest state comes back, on the default tessellation
  // and on this coarse one (whose lower lip's free edge the broad smile once everted into a
  // second rest state 3.5 mm off; the lip hinges keep it from staying there: docs/muscles.md).
  FaceRig rig = *FaceRig::create(referenceMask());
  for (FaceRig* r : {&rig, &coarseRig}) {
    ASSERT_TRUE(r->setExpression("happiness_2").ok());
    r->settle(quickSettle());
    ASSERT_TRUE(r->setExpression("neutral").ok());
    r->settle(quickSettle());
    float back = 0.0f;
    const std::vector<glm::vec3> q = r->positions();
    for (size_t i = 0; i < q.size(); ++i)
      back = std::max(back, glm::length(q[i] - r->restMesh().mesh.positions[i]));
    EXPECT_LT(back, 0.05f);
  }
}

// Kinetic + springs + rest feedback - F.(x - x0) under constant forces F: the energy a damped
// explicit step can only take out.
double dampedEnergy(const FaceRig& rig, const std::vector<glm::vec3>& forces) {
  const std::vector<glm::vec3>& rest = rig.restMesh().mesh.positions;
  const std::vector<glm::vec3> p = rig.positions();
  double work = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    work += glm::dot(glm::dvec3(forces[i]), glm::dvec3(p[i] - rest[i]));
  return rig.solver().kineticEnergy() + rig.solver().springEnergy() - work;
}

// Under constant forces the damped system's energy including the forces' potential
// (kinetic + springs + rest feedback - F.(x - x0)) can only decrease.
TEST(FaceRig, DampedEnergyDecreasesUnderConstantForces) {
  FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  ASSERT_TRUE(rig.setExpression("surprise").ok());
  std::vector<glm::vec3> forces;
  rig.muscles().forces(rig.amplitudes(), forces);
  const auto energy = [&] { return dampedEnergy(rig, forces); };
  double previous = energy();
  for (int f = 0; f < 40; ++f) {
    rig.advance(1.0f / 60.0f);
    const double e = energy();
    EXPECT_LE(e, previous + 1e-6 * std::abs(previous) + 1e-3) << "frame " << f;
    previous = e;
  }
  EXPECT_LT(previous, 0.0);  // it went down from 0 at rest
}

// The same with the lips pressed into each other (the pucker at 2, which carried one lip
// through the other before their contact): the contact's inelastic impulses only take energy
// out (its push apart inside the thickness could add some: it does not show).
TEST(FaceRig, DampedEnergyDecreasesWithTheLipsPressed) {
  FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  ASSERT_TRUE(rig.setAmplitude("orbicularis_oris_pucker", kMaxActionAmplitude).ok());
  std::vector<glm::vec3> forces;
  rig.muscles().forces(rig.amplitudes(), forces);
  const auto energy = [&] { return dampedEnergy(rig, forces); };
  double previous = energy();
  size_t pushed = 0;
  for (int f = 0; f < 60; ++f) {
    rig.advance(1.0f / 60.0f);
    pushed += rig.solver().contactsPushing();
    const double e = energy();
    EXPECT_LE(e, previous + 1e-6 * std::abs(previous) + 1e-3) << "frame " << f;
    previous = e;
  }
  EXPECT_GT(pushed, 0u);  // the lips met
}

// The lips' contact is a filter on the steps in which the lips come within its thickness, no
// force and no change of mass or step: where they never do, the face moves exactly as without
// it, bit for bit (a pose set and released again). The pucker at 2, which presses them
// together, is where it acts (the check can fail).
TEST(FaceRig, LipContactThatNeverActsChangesNothing) {
  FaceRigOptions without = coarse();
  without.lipContactRows = 0;
  for (const char* pose : {"surprise", "happiness_2", "scepticism"}) {
    FaceRig rig = *FaceRig::create(referenceMask(), coarse());
    FaceRig plain = *FaceRig::create(referenceMask(), without);
    for (FaceRig* r : {&rig, &plain}) ASSERT_TRUE(r->setExpression(pose).ok());
    for (int f = 0; f < 40; ++f) {
      if (f == 20)
        for (FaceRig* r : {&rig, &plain}) ASSERT_TRUE(r->setExpression("neutral").ok());
      rig.advance(1.0f / 30.0f);
      plain.advance(1.0f / 30.0f);
      ASSERT_EQ(rig.solver().contactsPushing(), 0u) << pose << " frame " << f;
      ASSERT_EQ(rig.positions(), plain.positions()) << pose << " frame " << f;
    }
  }
  FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  FaceRig plain = *FaceRig::create(referenceMask(), without);
  size_t pushed = 0;
  for (FaceRig* r : {&rig, &plain})
    ASSERT_TRUE(r->setAmplitude("orbicularis_oris_pucker", kMaxActionAmplitude).ok());
  for (int f = 0; f < 20; ++f) {
    rig.advance(1.0f / 30.0f);
    plain.advance(1.0f / 30.0f);
    pushed += rig.solver().contactsPushing();
  }
  EXPECT_GT(pushed, 0u);
  EXPECT_NE(rig.positions(), plain.positions());
}

TEST(FaceRig, StaysFiniteAndBoundedAtExtremes) {
  for (const float k : {1e-3f, 200.0f, 1e6f}) {
    FaceRigOptions o = coarse();
    o.springs.edgeStiffness = k;
    o.springs.bendStiffness = k;
    o.solver.restStiffness = k < 1.0f ? 0.0f : 20.0f;
    FaceRig rig = *FaceRig::create(referenceMask(), o);
    ASSERT_TRUE(
        rig.setAmplitudes(std::vector<double>(rig.muscles().actionCount(), kMaxActionAmplitude))
            .ok());
    for (const float frame : {1.0f / 240.0f, 1.0f / 24.0f, 1.0f}) {
      const StepSummary s = rig.advance(frame);
      EXPECT_GE(s.substeps, 1);
    }
    for (const glm::vec3& p : rig.positions()) {
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << k;
      ASSERT_LT(glm::length(p), 5000.0f) << k;
    }
  }
}

TEST(FaceRig, BadAmplitudesAreRefusedAndLeaveTheStateAlone) {
  FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  ASSERT_TRUE(rig.setAmplitude("jaw_open", 0.5).ok());
  EXPECT_FALSE(rig.setAmplitude("jaw_open", -0.1).ok());
  EXPECT_FALSE(rig.setAmplitude("jaw_open", std::nan("")).ok());
  EXPECT_FALSE(rig.setAmplitude("jaw_open", 2.5).ok());
  EXPECT_FALSE(rig.setAmplitudes({1.0, 2.0}).ok());
  Status unknown = rig.setAmplitude("jaw_wiggle", 1.0);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("jaw_wiggle"), std::string::npos);
  EXPECT_FALSE(rig.setExpression("grumpy").ok());
  EXPECT_EQ(rig.amplitudes()[*rig.muscles().find("jaw_open")], 0.5);
}

TEST(FaceRig, ExpressionPresetsDoWhatTheirNamesSay) {
  FaceRig rig = *FaceRig::create(referenceMask(), coarse());
  const auto poseAt = [&](const char* expression, const char* point) {
    rig.resetToRest();
    EXPECT_TRUE(rig.setExpression(expression).ok());
    rig.settle(quickSettle());
    const uint32_t v = vertexNear(pointUv(point));
    return rig.positions()[v] - rig.restMesh().mesh.positions[v];
  };
  EXPECT_LT(poseAt("surprise", "chin").y, -2.0f);
  EXPECT_GT(poseAt("happiness_1", "mouth_corner_l").y, 1.0f);
  EXPECT_GT(poseAt("happiness_2", "mouth_corner_r").y, 1.0f);
  EXPECT_GT(poseAt("disgust", "nose_wing_l").y, 0.5f);
  EXPECT_EQ(glm::length(poseAt("neutral", "chin")), 0.0f);
}

TEST(FaceRig, TheRestFeedbackIsFlooredPerAreaOfSkinAndKeepsTheSubstep) {
  // Each node's k_r and k_n scaled by max(1, A / kRestReferenceArea) (in the solver's order),
  // the jaw's drive likewise, and the masses of the larger nodes raised so that the stable
  // substep is the per-node feedback's. The coarse grid's nodes are up to 3.8 times the
  // reference; with a reference of 0 the feedback is per node everywhere.
  const FaceRig& rig = restRig();
  const std::vector<float> area = restAreaScale(rig.restMesh().mesh, kRestReferenceArea);
  const SpringModel& m = rig.solver().model();
  ASSERT_EQ(m.restScale.size(), area.size());
  for (size_t i = 0; i < area.size(); ++i) ASSERT_EQ(m.restScale[i], area[m.order[i]]) << i;
  EXPECT_GT(*std::max_element(area.begin(), area.end()), 2.0f);
  FaceRigOptions perNode = coarse();
  perNode.restReferenceArea = 0.0;
  const FaceRig node = *FaceRig::create(referenceMask(), perNode);
  EXPECT_TRUE(node.solver().model().restScale.empty() ||
              std::all_of(node.solver().model().restScale.begin(),
                          node.solver().model().restScale.end(),
                          [](float s) { return s == 1.0f; }));
  EXPECT_GE(rig.solver().stableTimeStep(), 0.999f * node.solver().stableTimeStep());
  for (const ActionInfluence::Jaw& j :
       node.muscles().influence(*node.muscles().find("jaw_open")).jaws)
    for (float a : j.areaScale) EXPECT_EQ(a, 1.0f);
  const ActionInfluence::Jaw& jaw =
      rig.muscles().influence(*rig.muscles().find("jaw_open")).jaws.at(0);
  for (size_t k = 0; k < jaw.vertices.size(); ++k)
    ASSERT_EQ(jaw.areaScale[k], area[jaw.vertices[k]]) << k;
  FaceRigOptions bad;
  bad.restReferenceArea = -1.0;
  EXPECT_FALSE(bad.validate().ok());
}

TEST(FaceRig, TheCoarseGridsLargerNodesDoNotMoveMuchFurther) {
  // Mentalis raises the chin on the coarse grid (2 samples per patch, nodes up to 3.8 times
  // kRestReferenceArea, the chin's 3.0) about as far as on one with 3 (its chin's 1.3): the
  // floor gives the larger nodes the feedback per area. With the feedback per node everywhere
  // the coarse grid's chin rose 1.7 times as far.
  const auto chinRise = [](int samples, double referenceArea) {
    FaceRigOptions o = coarse();
    o.tessellation.samplesPerPatch = samples;
    o.restReferenceArea = referenceArea;
    FaceRig rig = *FaceRig::create(referenceMask(), o);
    EXPECT_TRUE(rig.setAmplitude("mentalis", 1.0).ok());
    EXPECT_TRUE(rig.settle(quickSettle()).converged);
    uint32_t chin = 0;
    for (const PointVertex& p : rig.restMesh().points)
      if (p.id == "chin") chin = p.vertex;
    return double(rig.positions()[chin].y - rig.restMesh().mesh.positions[chin].y);
  };
  const double coarseRise = chinRise(2, kRestReferenceArea);
  const double finerRise = chinRise(3, kRestReferenceArea);
  EXPECT_GT(finerRise, 1.0);
  EXPECT_NEAR(coarseRise / finerRise, 1.0, 0.1);
  EXPECT_GT(chinRise(2, 0.0) / finerRise, 1.5);  // what the per-node feedback gave
}

// Muscles live on the mask: on a transferred face (proportions, orientation, triangulation
// all different) the same actions move the same landmarks the same way, in that face's frame.
TEST(FaceRig, ActionsWorkTheSameOnATransferredFace) {
  using namespace testing_faces;
  const FaceTransform t = broadTurned();
  IrregularFaceOptions io;
  const TriMesh face = irregularFace(t, io);
  Expected<TransferResult> transferred =
      transferMask(referenceMask(), face, irregularFaceLandmarks(t, io));
  ASSERT_TRUE(transferred.ok()) << transferred.error().message;
  FaceRig rig = *FaceRig::create(transferred->mask, coarse());
  const glm::dmat3 back = glm::inverse(t.linear);
  struct Probe {
    const char* action;
    glm::dvec2 uv;
  };
  const std::vector<Probe> probes = {
      {"zygomatic_major_l", pointUv("mouth_corner_l")},
      {"zygomatic_major_r", pointUv("mouth_corner_r")},
      {"frontalis_inner_l", field("frontalis_inner_l").insertion},
      {"corrugator_r", field("corrugator_r").insertion},
      {"jaw_open", pointUv("chin")},
      {"levator_labii_alaeque_l", pointUv("nose_wing_l")},
  };
  for (const Probe& p : probes) {
    rig.resetToRest();
    ASSERT_TRUE(rig.setAmplitudes(std::vector<double>(rig.muscles().actionCount(), 0.0)).ok());
    ASSERT_TRUE(rig.setAmplitude(p.action, 1.0).ok());
    EXPECT_TRUE(rig.settle(quickSettle()).converged) << p.action;
    // The transferred face's sprung mesh has the reference's (u, v) sampling.
    const uint32_t v = vertexNear(p.uv);
    const glm::dvec3 moved =
        back * glm::dvec3(rig.positions()[v] - rig.restMesh().mesh.positions[v]);
    const glm::dvec3 reference(moveAt(p.action, p.uv));
    const double cosine =
        glm::dot(moved, reference) / (glm::length(moved) * glm::length(reference));
    EXPECT_GT(cosine, 0.8) << p.action;
    EXPECT_GT(glm::length(moved), 0.4 * glm::length(reference)) << p.action;
    EXPECT_LT(glm::length(moved), 2.5 * glm::length(reference)) << p.action;
  }
}

}  // namespace
}  // namespace mimic
