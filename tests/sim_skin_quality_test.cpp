// Skin quality: under the expression presets the sprung skin must stretch, compress and fold
// smoothly, never turn triangles over (a triangle folded onto its neighbour reads as a black
// crack in a render, and no wrinkle bulge can sit on it). Measured on the default face, under
// the presets and under every action alone.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/sim/face_rig.h"
#include "mimic/transfer/mask_transfer.h"
#include "test_meshes.h"
#include "transfer_faces.h"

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

// The transfer tests' broad, turned, re-meshed face (tests/transfer_faces.h), its mask
// transferred from the reference one: the face skin_folds_bench measures beside the default.
const WrinkleMask& transferredMask() {
  static const WrinkleMask mask = [] {
    Expected<WrinkleMask> m = testing_faces::broadTurnedMask();
    EXPECT_TRUE(m.ok()) << m.error().message;
    return *m;
  }();
  return mask;
}

FaceRig& transferredRig() {
  static FaceRig rig = *FaceRig::create(transferredMask());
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
  for (const char* e :
       {"neutral", "disgust", "surprise", "happiness_1", "happiness_2", "scepticism", "really"})
    EXPECT_EQ(turnedOver(rest, settledUnder(e)).size(), 0u) << e;
}

// Each action alone, settled at `amplitude`: the triangles it turns over. Only the subject's
// left and the midline actions: a right action is the mirror image of the left one on the
// symmetric default face (sim_face_rig_test checks it to 0.02 mm).
struct ActionFolds {
  std::string id;
  std::vector<size_t> turned;
};

std::vector<ActionFolds> singleActionFolds(double amplitude) {
  FaceRig& rig = defaultRig();
  const size_t n = rig.muscles().actionCount();
  SettleOptions quick;  // rest within 0.2 mm/s, as sim_face_rig_test settles
  quick.speedTolerance = 0.2;
  quick.frameTime = 1.0f / 30.0f;
  std::vector<ActionFolds> out;
  for (size_t a = 0; a < n; ++a) {
    const std::string& id = rig.muscles().action(a).id;
    if (id.size() > 2 && id.substr(id.size() - 2) == "_r") continue;
    std::vector<double> amps(n, 0.0);
    amps[a] = amplitude;
    rig.resetToRest();
    EXPECT_TRUE(rig.setAmplitudes(amps).ok());
    EXPECT_TRUE(rig.settle(quick).converged) << id;
    out.push_back({id, turnedOver(rig.restMesh().mesh, rig.positions())});
  }
  return out;
}

TEST(SkinQuality, EverySingleActionAtFullAmplitudeTurnsNoTriangleOver) {
  const std::vector<ActionFolds> folds = singleActionFolds(1.0);
  EXPECT_EQ(folds.size(), 17u);  // 11 left actions and 6 midline ones
  for (const ActionFolds& f : folds) EXPECT_EQ(f.turned.size(), 0u) << f.id;
}

// `id` alone on `rig`, settled at `amplitude`: the triangles it turns over.
std::vector<size_t> foldsOf(FaceRig& rig, const std::string& id, double amplitude) {
  SettleOptions quick;  // as singleActionFolds
  quick.speedTolerance = 0.2;
  quick.frameTime = 1.0f / 30.0f;
  std::vector<double> amps(rig.muscles().actionCount(), 0.0);
  amps[*rig.muscles().find(id)] = amplitude;
  rig.resetToRest();
  EXPECT_TRUE(rig.setAmplitudes(amps).ok());
  EXPECT_TRUE(rig.settle(quick).converged) << id;
  return turnedOver(rig.restMesh().mesh, rig.positions());
}

TEST(SkinQuality, TheCheekNoseAndLipMusclesFoldNothingPastFullAmplitude) {
  // Their fields were the ones that folded the cheek and the side of the nose at 1.5 and 2
  // (zygomatic major 24 and 32 triangles lateral of the mouth corner, zygomatic minor 16 at 2
  // above it, nasalis 16 at 2 beside the stiff nasal dorsum, levator labii alaeque nasi 4 and
  // 8 above the nose wing; docs/muscles.md). Now the pull falls evenly along the whole muscle
  // and toward the nasal bridge, and nothing turns over up to the largest amplitude a user can
  // set.
  for (const char* id :
       {"zygomatic_major_l", "zygomatic_minor_l", "nasalis_l", "levator_labii_alaeque_l"})
    for (const double amplitude : {1.5, kMaxActionAmplitude})
      EXPECT_EQ(foldsOf(defaultRig(), id, amplitude).size(), 0u) << id << " at " << amplitude;
  // Orbicularis oris tightening, a ring of 42 x 17 mm, pushed the lower lip up toward its free
  // edge while drawing it in, and the lip bunched at its midline (4 triangles at 2; none at
  // 1.5). Its ring is now 54 x 15 mm: the corners drawn in further, the lower lip pressed less.
  EXPECT_EQ(foldsOf(defaultRig(), "orbicularis_oris_tighten", kMaxActionAmplitude).size(), 0u);
}

TEST(SkinQuality, TheNoseCheekAndLipMusclesFoldNothingAtTwiceFullAmplitudeOnATransferredFace) {
  // The broad face's nodes carry more skin each, so the same field moves it 1.2-1.4 times as
  // far: nasalis folded 14 and 12 triangles there at amplitude 2 (the line inside the stiff
  // dorsum), levator labii alaeque nasi 11 and 6, zygomatic minor 20 (and one on its right
  // side with its zone 4 mm lateral of the insertion instead of 5), the lip tightener 9. The
  // face is not symmetric, so both sides.
  for (const char* id :
       {"nasalis_l", "nasalis_r", "levator_labii_alaeque_l", "levator_labii_alaeque_r",
        "zygomatic_minor_l", "zygomatic_minor_r", "orbicularis_oris_tighten"})
    EXPECT_EQ(foldsOf(transferredRig(), id, kMaxActionAmplitude).size(), 0u) << id;
}

TEST(SkinQuality, AtTwiceFullAmplitudeSingleActionsFoldOnlyLocally) {
  // Amplitude 2 is twice the full contraction, past what a face does: a muscle may then bunch
  // the skin beyond what the grid resolves where it pulls hardest, but only there (within its
  // own blurred field) and over under 0.1 % of the skin (mentalis, with the groove's hinges, 8
  // of 46,432 triangles in the mentolabial groove; 24 without). jaw_open folds nothing at all
  // (JawOpenPartsTheLipsWithoutFolds).
  const TriMesh& rest = defaultRig().restMesh().mesh;
  const MuscleRig& muscles = defaultRig().muscles();
  for (const ActionFolds& f : singleActionFolds(2.0)) {
    EXPECT_LT(f.turned.size(), rest.triangles.size() / 1000) << f.id;
    const ActionInfluence& inf = muscles.influence(*muscles.find(f.id));
    std::vector<bool> reached(rest.vertexCount(), false);
    for (uint32_t v : inf.vertices) reached[v] = true;
    for (size_t t : f.turned) {
      const auto& tri = rest.triangles[t];
      EXPECT_TRUE(reached[tri[0]] || reached[tri[1]] || reached[tri[2]])
          << f.id << " folds triangle " << t << " outside its field";
    }
  }
}

// jaw_open alone on `rig`, settled at `amplitude`: every other action at 0, whatever the
// shared rig held from the test before (foldsOf leaves its action set).
std::vector<glm::vec3> jawOpen(FaceRig& rig, double amplitude) {
  std::vector<double> amps(rig.muscles().actionCount(), 0.0);
  amps[*rig.muscles().find("jaw_open")] = amplitude;
  rig.resetToRest();
  EXPECT_TRUE(rig.setAmplitudes(amps).ok());
  EXPECT_TRUE(rig.settle().converged) << amplitude;
  return rig.positions();
}

// With the mouth opening (mask_tessellation.h) the jaw parts the lips instead of stretching
// closed ones. About an opening axis below the joints (the condyles' forward glide), with its
// weight fading gently over the side of the jaw and the skin's anchor moving with the bone, it
// turns no triangle over on either face at any amplitude a user can set, and the skin comes to
// rest within settle's 4 s (docs/muscles.md: 202 and 278 triangles on the default face at 1.5
// and 2, 119 and 260 on the transferred one, creeping past 4 s, about the joints alone).
TEST(SkinQuality, JawOpenPartsTheLipsWithoutFolds) {
  for (FaceRig* rig : {&defaultRig(), &transferredRig()}) {
    const MaskMesh& mm = rig->restMesh();
    ASSERT_TRUE(mm.mouth.has_value());
    for (const double amplitude : {1.0, 1.5, kMaxActionAmplitude})
      EXPECT_EQ(turnedOver(mm.mesh, jawOpen(*rig, amplitude)).size(), 0u) << amplitude;
  }
}

TEST(SkinQuality, TheLipsPartWithTheJawAndNeutralStaysAtRest) {
  for (FaceRig* rig : {&defaultRig(), &transferredRig()}) {
    const MaskMesh& mm = rig->restMesh();
    ASSERT_TRUE(mm.mouth.has_value());
    const int centre = (mm.mouth->firstColumn + mm.mouth->lastColumn) / 2;
    const uint32_t upper = mm.vertex(centre, mm.mouth->row);
    const uint32_t lower = mm.vertex(centre, mm.mouth->row - 1);
    const auto gap = [&](const std::vector<glm::vec3>& p) {
      return glm::length(p[upper] - p[lower]);
    };
    // Neutral: exactly the rest mesh, the strip at its rest width (about a grid row, 1.5 mm).
    rig->resetToRest();
    ASSERT_TRUE(rig->setExpression("neutral").ok());
    rig->settle();
    EXPECT_EQ(rig->positions(), mm.mesh.positions);
    const float rest = gap(mm.mesh.positions);
    EXPECT_LT(rest, 2.0f);
    // The gap grows with the jaw; the lower lip follows the jaw, the upper lip stays.
    const std::vector<glm::vec3> half = jawOpen(*rig, 0.5), full = jawOpen(*rig, 1.0);
    EXPECT_GT(gap(half), rest + 5.0f);
    EXPECT_GT(gap(full), gap(half) + 5.0f);
    EXPECT_GT(gap(full), 15.0f);  // 22.7 mm on the default face
    EXPECT_LT(glm::length(full[upper] - mm.mesh.positions[upper]), 0.5f);
    // Across the opening, every pair of facing lip vertices parts.
    for (int c = mm.mouth->firstColumn + 1; c < mm.mouth->lastColumn; ++c) {
      const uint32_t a = mm.vertex(c, mm.mouth->row), b = mm.vertex(c, mm.mouth->row - 1);
      EXPECT_GT(glm::length(full[a] - full[b]),
                glm::length(mm.mesh.positions[a] - mm.mesh.positions[b]))
          << c;
    }
  }
}

// --- The lips do not pass through each other ---

using testing_meshes::trianglesIntersect;

// Pairs of intersecting triangles between the upper lip and the lower lip: the skin's
// triangles within 8 grid rows above and below the slit, from 3 columns beyond each corner
// (more than the rig's contact surfaces cover, so that a crossing beside them counts too).
int lipCrossings(const MaskMesh& mm, const std::vector<glm::vec3>& p) {
  const MouthSlit& s = *mm.mouth;
  std::vector<int> side(mm.mesh.vertexCount(), 0);
  for (int c = std::max(0, s.firstColumn - 3); c <= std::min(mm.columns - 1, s.lastColumn + 3); ++c)
    for (int k = 0; k <= 8; ++k) {
      if (s.row + k < mm.rows) side[mm.vertex(c, s.row + k)] = 1;
      if (s.row - 1 - k >= 0) side[mm.vertex(c, s.row - 1 - k)] = 2;
    }
  std::vector<std::array<uint32_t, 3>> lip[2];
  for (const auto& t : mm.mesh.triangles)
    if (side[t[0]] != 0 && side[t[1]] == side[t[0]] && side[t[2]] == side[t[0]])
      lip[side[t[0]] - 1].push_back(t);
  int n = 0;
  for (const auto& x : lip[0])
    for (const auto& y : lip[1]) n += trianglesIntersect(p, x, y);
  return n;
}

// The coarse tessellation (2 samples per patch, no refinement), `--density 2 --refinement 1`.
FaceRig coarseRig(const WrinkleMask& mask) {
  FaceRigOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.tessellation.wrinkleRefinement = 1;
  return *FaceRig::create(mask, o);
}

// `id` alone on `rig`, settled at `amplitude` as singleActionFolds: the lips' crossings.
int lipCrossingsUnder(FaceRig& rig, const std::string& id, double amplitude) {
  foldsOf(rig, id, amplitude);
  return lipCrossings(rig.restMesh(), rig.positions());
}

// Without the lips' contact (docs/muscles.md, "Contact between the lips"; `lipContactRows = 0`),
// the pucker carries one lip through the other behind their free edges: intersecting triangle
// pairs at 1 / 1.5 / 2, 0 / 7 / 13 on the default face, 0 / 6 / 14 on the transferred one,
// 7 / 13 / 23 and 10 / 17 / 17 on their coarse tessellations. With it, none, and every case
// comes to rest (foldsOf checks it). The tightener at 2 on the coarse transferred face (4
// crossings before folds' ring) stays at 0.
TEST(SkinQuality, TheLipsDoNotPassThroughEachOther) {
  for (FaceRig* rig : {&defaultRig(), &transferredRig()}) {
    for (const double amplitude : {1.0, 1.5, kMaxActionAmplitude})
      EXPECT_EQ(lipCrossingsUnder(*rig, "orbicularis_oris_pucker", amplitude), 0) << amplitude;
    rig->resetToRest();
    ASSERT_TRUE(rig->setExpression("neutral").ok());
    rig->settle();
    EXPECT_EQ(rig->solver().contactsPushing(), 0u);  // the lips at rest do not touch
  }
  FaceRig coarseDefault = coarseRig(referenceMask());
  FaceRig coarseTransferred = coarseRig(transferredRig().mask());
  for (FaceRig* rig : {&coarseDefault, &coarseTransferred})
    for (const double amplitude : {1.0, 1.5, kMaxActionAmplitude})
      EXPECT_EQ(lipCrossingsUnder(*rig, "orbicularis_oris_pucker", amplitude), 0) << amplitude;
  EXPECT_EQ(lipCrossingsUnder(coarseTransferred, "orbicularis_oris_tighten", kMaxActionAmplitude),
            0);
}

// A lip's free edge folded over onto the skin beside it (the free row's triangles turned flat
// onto the next row's, a crease of 180 degrees that every spring's length allows) must not stay
// there when the pose is released: the lip hinges (FaceRigOptions::lipHingeRings) bring it back.
// Without them the transferred face stayed 3.1 mm off after surprise, its coarse tessellation
// 3.9 mm after happiness_2 (the lower lip's free edge, docs/muscles.md).
TEST(SkinQuality, AReleasedPoseBringsTheLipsFreeEdgesBackToRest) {
  FaceRigOptions coarse;
  coarse.tessellation.samplesPerPatch = 2;
  coarse.tessellation.wrinkleRefinement = 1;
  FaceRig coarseRig = *FaceRig::create(transferredMask(), coarse);
  struct Case {
    FaceRig* rig;
    const char* expression;
  };
  for (const Case& c : {Case{&transferredRig(), "surprise"}, Case{&coarseRig, "happiness_2"}}) {
    FaceRig& rig = *c.rig;
    ASSERT_GT(rig.solver().model().hingeCount(), 0u);
    SettleOptions s;
    s.speedTolerance = 0.02;
    rig.resetToRest();
    ASSERT_TRUE(rig.setExpression(c.expression).ok());
    EXPECT_TRUE(rig.settle(s).converged) << c.expression;
    ASSERT_TRUE(rig.setExpression("neutral").ok());
    EXPECT_TRUE(rig.settle(s).converged) << c.expression;
    const std::vector<glm::vec3> p = rig.positions();
    float off = 0.0f;
    for (size_t i = 0; i < p.size(); ++i)
      off = std::max(off, glm::length(p[i] - rig.restMesh().mesh.positions[i]));
    EXPECT_LT(off, 0.01f) << c.expression;
  }
}

// A jaw open at twice full amplitude and released at once flings the lower lip back at up to
// 2,000 mm/s, 10 mm a substep: with the skin's damping 20 % below the default (a scene's
// skin.damping 1.6) it went through the upper lip behind its free edge between two steps, and the
// contact, which judges each pair by where it is at a step's start, then held it there: 8
// crossing triangle pairs, 3.5 mm off rest for good (release_bench: the transferred face 4.3 mm
// the same way). The substeps in which the lips, close, close faster than the contact's thickness
// a step are split (SpringContact::splits), and the lips come back.
TEST(SkinQuality, AJawReleasedAtOnceDoesNotCarryOneLipThroughTheOther) {
  FaceRigOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.tessellation.wrinkleRefinement = 1;
  o.solver.damping *= 0.8f;
  FaceRig rig = *FaceRig::create(referenceMask(), o);
  SettleOptions s;
  s.speedTolerance = 0.02;
  ASSERT_TRUE(rig.setAmplitude("jaw_open", kMaxActionAmplitude).ok());
  EXPECT_TRUE(rig.settle(s).converged);
  ASSERT_TRUE(rig.setAmplitude("jaw_open", 0.0).ok());
  // The first frames, in which the lip flies back: more substeps than the stable step's.
  const int plain = int(std::ceil(double(1.0f / 60.0f) / double(rig.solver().stableTimeStep())));
  int substeps = 0;
  for (int f = 0; f < 6; ++f) substeps += rig.advance(1.0f / 60.0f).substeps;
  EXPECT_GT(substeps, 6 * plain);
  EXPECT_EQ(lipCrossings(rig.restMesh(), rig.positions()), 0);
  EXPECT_TRUE(rig.settle(s).converged);
  const std::vector<glm::vec3> p = rig.positions();
  float off = 0.0f;
  for (size_t i = 0; i < p.size(); ++i)
    off = std::max(off, glm::length(p[i] - rig.restMesh().mesh.positions[i]));
  EXPECT_LT(off, 0.01f);
}

// Under the lip tightener at twice full amplitude a wing triangle of a lip hinge on the coarse
// transferred face collapses to a few percent of its rest area. A hinge whose force were not
// the gradient of its energy there (|n|^2 floored, as before) keeps the lip's free edge moving
// at 40 mm/s after 8 s; with the wings fading out the skin comes to rest.
TEST(SkinQuality, TheLipsComeToRestUnderTheTightenerAtTwiceFullAmplitudeOnACoarseFace) {
  FaceRigOptions coarse;
  coarse.tessellation.samplesPerPatch = 2;
  coarse.tessellation.wrinkleRefinement = 1;
  FaceRig rig = *FaceRig::create(transferredMask(), coarse);
  ASSERT_GT(rig.solver().model().hingeCount(), 0u);
  ASSERT_TRUE(rig.setAmplitude("orbicularis_oris_tighten", 2.0).ok());
  const SettleSummary s = rig.settle();
  EXPECT_TRUE(s.converged) << s.maxSpeed << " mm/s after " << s.seconds << " s";
}

// On the coarse tessellations (2 samples per patch, no wrinkle refinement) the nodes carry up
// to 3.8 (default mask) and 5.0 (transferred) times kRestReferenceArea of skin each, and the
// muscles' force density pulled them as hard per mm^2 as the default grid's against a rest
// feedback per node: mentalis folded 6 triangles at amplitude 1 on both faces, and on the
// transferred one the orbital orbicularis oculi 5 a side, zygomatic minor 2 and 3, jaw_clench
// 4, happiness_2 4 and really 2 (this settle). With the feedback floored per area they fold
// nothing.
TEST(SkinQuality, TheCoarseFacesLargerNodesFoldNothingAtFullAmplitude) {
  FaceRigOptions coarse;
  coarse.tessellation.samplesPerPatch = 2;
  coarse.tessellation.wrinkleRefinement = 1;
  FaceRig plain = *FaceRig::create(referenceMask(), coarse);
  EXPECT_EQ(foldsOf(plain, "mentalis", 1.0).size(), 0u);
  FaceRig transferred = *FaceRig::create(transferredMask(), coarse);
  for (const char* id : {"orbicularis_oculi_orbital_l", "orbicularis_oculi_orbital_r",
                         "zygomatic_minor_l", "zygomatic_minor_r", "mentalis", "jaw_clench"})
    EXPECT_EQ(foldsOf(transferred, id, 1.0).size(), 0u) << id;
  SettleOptions quick;  // as foldsOf
  quick.speedTolerance = 0.2;
  quick.frameTime = 1.0f / 30.0f;
  for (const char* e : {"happiness_2", "really"}) {
    transferred.resetToRest();
    ASSERT_TRUE(transferred.setExpression(e).ok());
    EXPECT_TRUE(transferred.settle(quick).converged) << e;
    EXPECT_EQ(turnedOver(transferred.restMesh().mesh, transferred.positions()).size(), 0u) << e;
  }
}

// The hinges sit on the lips only: their triangles touch the slit's free rows (or the rings
// around them), and a hinge's far wing lies one grid step further, so every hinge vertex is
// within lipHingeRings + 1 rows and columns of the free rows; none without a slit or rings.
TEST(SkinQuality, TheLipHingesLieAlongTheMouthSlit) {
  FaceRigOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.tessellation.wrinkleRefinement = 1;
  o.grooveHingeRows = 0;  // the lips' alone (the groove's: TheGrooveHingesLieUnderTheMouth)
  for (const int rings : {1, 2}) {
    o.lipHingeRings = rings;
    const FaceRig rig = *FaceRig::create(referenceMask(), o);
    const MaskMesh& mm = rig.restMesh();
    const SpringModel& m = rig.solver().model();
    ASSERT_GT(m.hingeCount(), size_t(3 * (mm.mouth->lastColumn - mm.mouth->firstColumn)));
    const int reach = rings + 1;
    for (const auto& h : m.hinges)
      for (const uint32_t v : h) {
        const int c = int(m.order[v]) % mm.columns, r = int(m.order[v]) / mm.columns;
        EXPECT_GE(c, mm.mouth->firstColumn - reach);
        EXPECT_LE(c, mm.mouth->lastColumn + reach);
        EXPECT_GE(r, mm.mouth->row - 1 - reach);
        EXPECT_LE(r, mm.mouth->row + reach);
      }
  }
  o.lipHingeRings = 0;
  EXPECT_EQ(FaceRig::create(referenceMask(), o)->solver().model().hingeCount(), 0u);
  o.lipHingeRings = 1;
  o.tessellation.mouthOpening = false;
  EXPECT_EQ(FaceRig::create(referenceMask(), o)->solver().model().hingeCount(), 0u);
  o.lipHingeRings = 9;
  EXPECT_FALSE(o.validate().ok());
  o.lipHingeRings = -1;
  EXPECT_FALSE(o.validate().ok());
}

// The groove's hinges (FaceRigOptions::grooveHingeRows) lie under the mouth: between the
// corners' columns, from below the lips down to the rows below the mentolabial wrinkle (a
// hinge's triangle one row or column beyond, its far wing one more), on the rows' and the
// diagonals' edges, at grooveHingeScale times the lips' stiffness.
TEST(SkinQuality, TheGrooveHingesLieUnderTheMouth) {
  FaceRigOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.tessellation.wrinkleRefinement = 1;
  o.grooveHingeRows = 0;
  const size_t lips = FaceRig::create(referenceMask(), o)->solver().model().hingeCount();
  o.grooveHingeRows = 3;
  const FaceRig rig = *FaceRig::create(referenceMask(), o);
  const MaskMesh& mm = rig.restMesh();
  const SpringModel& m = rig.solver().model();
  const WrinkleVertices* groove = mm.findWrinkle("mentolabial");
  ASSERT_NE(groove, nullptr);
  const int grooveRow = int(groove->vertices.front()) / mm.columns;
  ASSERT_LT(grooveRow, mm.mouth->row - 1);
  const int across = mm.mouth->lastColumn - mm.mouth->firstColumn;
  ASSERT_GT(m.hingeCount(), lips + size_t(across * (mm.mouth->row - grooveRow)));
  const float lipK = o.springs.hingeStiffness;
  size_t grooveHinges = 0;
  for (size_t h = 0; h < m.hingeCount(); ++h) {
    float lowest = 1e9f;
    for (const uint32_t v : m.hinges[h]) {
      const int c = int(m.order[v]) % mm.columns, r = int(m.order[v]) / mm.columns;
      lowest = std::min(lowest, float(r));
      EXPECT_GE(c, mm.mouth->firstColumn - 2);
      EXPECT_LE(c, mm.mouth->lastColumn + 2);
      EXPECT_GE(r, grooveRow - o.grooveHingeRows - 2);
      EXPECT_LE(r, mm.mouth->row + 2);
    }
    // Below the lips' reach a hinge is the groove's: grooveHingeScale times the lips' base
    // stiffness, times the skin zones' scale (1 on the chin, less toward the lips).
    if (lowest < float(mm.mouth->row - 3)) {
      ++grooveHinges;
      // None on a grid column's edge (the groove's floor rolls over about the rows).
      const int a = int(m.order[m.hinges[h][0]]), b = int(m.order[m.hinges[h][1]]);
      EXPECT_NE(std::abs(a - b), mm.columns) << h;
      EXPECT_LE(m.hingeStiffness[h], float(o.grooveHingeScale) * lipK * 1.0001f) << h;
      EXPECT_GT(m.hingeStiffness[h], 0.0f) << h;
    }
  }
  EXPECT_GT(grooveHinges, size_t(across * (mm.mouth->row - 3 - grooveRow)));
  o.grooveHingeRows = 17;
  EXPECT_FALSE(o.validate().ok());
  o.grooveHingeRows = 4;
  o.grooveHingeScale = -0.5;
  EXPECT_FALSE(o.validate().ok());
}

// Mentalis past full amplitude rolled the mentolabial groove over: the chin's upper slope
// (normals 26 degrees up) slid up and back along its own tangent plane, 7.4 mm at 2, under the
// lip's underside, which rose less, and the groove's floor turned into its roof, facing down:
// 12 and 24 triangles turned over at 1.5 and 2 on the default face, none crossing another (the
// walls do not pass through each other, so contact between them would not act). The groove's
// hinges make rolling it over cost bending energy; the chin rises as far at full amplitude.
TEST(SkinQuality, MentalisPastFullAmplitudeNoLongerRollsTheMentolabialGrooveOver) {
  FaceRig& rig = defaultRig();
  EXPECT_EQ(foldsOf(rig, "mentalis", 1.5).size(), 0u);
  EXPECT_LE(foldsOf(rig, "mentalis", kMaxActionAmplitude).size(), 8u);
  FaceRigOptions o;
  o.grooveHingeRows = 0;
  FaceRig plain = *FaceRig::create(referenceMask(), o);
  const MaskMesh& mm = rig.restMesh();
  const auto chin = std::find_if(mm.points.begin(), mm.points.end(),
                                 [](const PointVertex& p) { return p.id == "chin"; });
  ASSERT_NE(chin, mm.points.end());
  const auto chinRise = [&](FaceRig& r) {
    EXPECT_EQ(foldsOf(r, "mentalis", 1.0).size(), 0u);
    return r.positions()[chin->vertex].y - mm.mesh.positions[chin->vertex].y;
  };
  const float with = chinRise(rig), without = chinRise(plain);
  EXPECT_GT(without, 3.0f);  // 3.25 mm
  EXPECT_GT(with, 0.98f * without);
  EXPECT_LE(with, without);
}

}  // namespace
}  // namespace mimic
