#include "mimic/anim/frame_evaluator.h"

#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

using ::testing::HasSubstr;

Channel channel(ChannelTarget target, const std::vector<std::pair<double, double>>& keys,
                Interpolation mode = Interpolation::Linear) {
  Channel c;
  c.target = std::move(target);
  for (const auto& [t, v] : keys) {
    Key k;
    k.time = t;
    k.value = v;
    k.interpolation = mode;
    c.curve.keys.push_back(k);
  }
  updateDerivedHandles(c.curve);
  return c;
}

ChannelTarget action(const std::string& id) {
  return {ChannelKind::Action, id};
}

// A short shot at 24 fps: a smile that grows and fades, and the face ageing.
Scene smileScene() {
  Scene s;
  s.fps = 24.0;
  s.frameStart = 1;
  s.frameEnd = 14;
  s.channels.push_back(
      channel(action("zygomatic_major_l"), {{1.0 / 24, 0.2}, {6.0 / 24, 1.6}, {14.0 / 24, 0.3}}));
  s.channels.push_back(
      channel(action("zygomatic_major_r"), {{1.0 / 24, 0.2}, {6.0 / 24, 1.6}, {14.0 / 24, 0.3}}));
  s.channels.push_back(channel({ChannelKind::Age, ""}, {{0.0, 30.0}, {14.0 / 24, 75.0}}));
  return s;
}

// A coarser sprung mesh than the default keeps the tests fast; the code path is the same.
FrameEvaluatorOptions fastOptions() {
  FrameEvaluatorOptions o;
  o.tessellation.samplesPerPatch = 2;
  o.checkpointInterval = 4;
  o.settle.maxSeconds = 1.0;
  return o;
}

FrameEvaluator makeEvaluator(const Scene& scene, FrameEvaluatorOptions o = fastOptions()) {
  Expected<FrameEvaluator> e = FrameEvaluator::create(scene, referenceMask(), o);
  EXPECT_TRUE(e.ok()) << (e ? "" : e.error().message);
  return std::move(*e);
}

std::vector<FrameResult> evaluateRange(FrameEvaluator& e, int from, int to) {
  std::vector<FrameResult> out;
  for (int f = from; f <= to; ++f) {
    Expected<FrameResult> r = e.evaluate(f);
    EXPECT_TRUE(r.ok()) << f;
    out.push_back(std::move(*r));
  }
  return out;
}

void expectSameBytes(const FrameResult& a, const FrameResult& b) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  // Exact equality of every float: determinism is bytes, not tolerances.
  EXPECT_EQ(a.positions, b.positions) << "frame " << a.frame;
  EXPECT_EQ(a.normals, b.normals) << "frame " << a.frame;
  EXPECT_EQ(a.amplitudes, b.amplitudes);
  EXPECT_EQ(a.values.age, b.values.age);
}

TEST(FrameEvaluator, APartialRangeGivesTheSameBytesAsTheWholeShot) {
  const Scene scene = smileScene();
  FrameEvaluator whole = makeEvaluator(scene);
  const std::vector<FrameResult> full = evaluateRange(whole, 1, 14);

  FrameEvaluator tail = makeEvaluator(scene);
  const std::vector<FrameResult> part = evaluateRange(tail, 9, 14);
  EXPECT_EQ(part.front().warmupFrames, 8);  // frames 1-8 simulated, not returned
  for (size_t i = 0; i < part.size(); ++i) expectSameBytes(part[i], full[8 + i]);
  // The face moved: the test compares animation, not a face at rest.
  EXPECT_NE(full[5].positions, full[0].positions);
  EXPECT_NE(full[13].positions, full[5].positions);
}

TEST(FrameEvaluator, GoingBackRestartsFromACheckpointWithTheSameResult) {
  const Scene scene = smileScene();
  FrameEvaluator whole = makeEvaluator(scene);
  const std::vector<FrameResult> full = evaluateRange(whole, 1, 14);

  for (int interval : {4, 0}) {
    FrameEvaluatorOptions o = fastOptions();
    o.checkpointInterval = interval;
    FrameEvaluator e = makeEvaluator(scene, o);
    ASSERT_TRUE(e.evaluate(14).ok());
    Expected<FrameResult> back = e.evaluate(7);
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(back->restarted);
    // From the checkpoint at frame 5 (1 + 4) two frames are simulated; from the start six.
    EXPECT_EQ(back->warmupFrames, interval == 4 ? 1 : 6) << interval;
    expectSameBytes(*back, full[6]);
    Expected<FrameResult> again = e.evaluate(7);  // the state held is frame 7's
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->restarted);
    EXPECT_EQ(again->warmupFrames, 0);
    expectSameBytes(*again, full[6]);
  }
}

TEST(FrameEvaluator, TheShotOpensSettledUnderItsFirstFramesForces) {
  const Scene scene = smileScene();
  FrameEvaluatorOptions o = fastOptions();
  o.bulges = false;
  FrameEvaluator e = makeEvaluator(scene, o);
  Expected<FrameResult> first = e.evaluate(1);
  ASSERT_TRUE(first.ok());

  // The same settle, done by hand on a rig of the same face.
  FaceRigOptions ro;
  ro.tessellation = o.tessellation;
  ro.springs = springModelOptions(scene.skin);
  ro.solver = springSolverOptions(scene.skin);
  Expected<FaceRig> rig = FaceRig::create(referenceMask(), ro);
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig->setAmplitude("zygomatic_major_l", 0.2).ok());
  ASSERT_TRUE(rig->setAmplitude("zygomatic_major_r", 0.2).ok());
  rig->settle(o.settle);
  EXPECT_EQ(first->positions, rig->positions());
  EXPECT_NE(first->positions, rig->restMesh().mesh.positions);
}

TEST(FrameEvaluator, ANeutralYoungFaceStaysExactlyAtRest) {
  Scene scene;
  scene.frameStart = 0;
  scene.frameEnd = 5;
  scene.skin.age = 20.0;  // below AGE0: no dilatation, so no bulge either
  FrameEvaluator e = makeEvaluator(scene);
  for (int f = 0; f <= 5; ++f) {
    Expected<FrameResult> r = e.evaluate(f);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->positions, e.restMesh().mesh.positions) << f;
    EXPECT_EQ(r->bulge.verticesMoved, 0u);
  }
}

TEST(FrameEvaluator, OldCompressedSkinBulgesAndNormalsFollowTheSurface) {
  Scene scene;
  scene.frameStart = 1;
  scene.frameEnd = 3;
  scene.skin.age = 80.0;
  scene.channels.push_back(channel(action("frontalis_inner_l"), {{0.0, 1.5}}));
  scene.channels.push_back(channel(action("frontalis_inner_r"), {{0.0, 1.5}}));
  FrameEvaluatorOptions o = fastOptions();
  o.tessellation = {};  // the default mesh: bulges need a fine enough grid across a furrow
  FrameEvaluator e = makeEvaluator(scene, o);
  Expected<FrameResult> r = e.evaluate(2);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->bulge.ok);
  EXPECT_GT(r->bulge.maxDepth, 0.1);
  EXPECT_GT(r->bulge.verticesMoved, 100u);
  ASSERT_EQ(r->normals.size(), r->positions.size());
  const std::vector<glm::vec3> expected =
      computeVertexNormals(r->positions, e.restMesh().mesh.triangles);
  EXPECT_EQ(r->normals, expected);

  TriMesh mesh;
  e.meshOf(*r, &mesh);
  EXPECT_EQ(mesh.triangles, e.restMesh().mesh.triangles);
  EXPECT_EQ(mesh.positions, r->positions);
  EXPECT_TRUE(checkMesh(mesh).ok());
}

TEST(FrameEvaluator, ChannelValuesAreClampedToWhatTheModelsAccept) {
  Scene scene;
  scene.frameStart = 1;
  scene.frameEnd = 4;
  scene.channels.push_back(channel(action("jaw_open"), {{0.0, 5.0}}));   // > max
  scene.channels.push_back(channel(action("mentalis"), {{0.0, -1.0}}));  // < 0
  scene.channels.push_back(channel(action("procerus"), {{0.0, 0.5}}));   // fine
  scene.channels.push_back(channel({ChannelKind::Emphasis, "forehead_1"}, {{0.0, 2.0}}));
  FrameEvaluator e = makeEvaluator(scene);
  Expected<FrameResult> r = e.evaluate(1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->clampedAmplitudes, 2u);
  const WrinkleMask& mask = e.rig().mask();
  for (size_t i = 0; i < mask.actions.size(); ++i) {
    const std::string& id = mask.actions[i].id;
    const double want = id == "jaw_open" ? kMaxActionAmplitude : id == "procerus" ? 0.5 : 0.0;
    EXPECT_EQ(r->amplitudes[i], want) << id;
  }
  EXPECT_EQ(r->values.actions.at("jaw_open"), kMaxActionAmplitude);
  EXPECT_EQ(r->values.emphasis.at("forehead_1"), 2.0);
}

TEST(FrameEvaluator, RefusesBadScenesAndFrames) {
  Scene unknown = smileScene();
  unknown.channels.push_back(channel(action("wiggle_ears"), {{0.0, 1.0}}));
  Expected<FrameEvaluator> e = FrameEvaluator::create(unknown, referenceMask(), fastOptions());
  ASSERT_FALSE(e.ok());
  EXPECT_THAT(e.error().message, HasSubstr("wiggle_ears"));

  Scene badFps = smileScene();
  badFps.fps = 0.0;
  EXPECT_FALSE(FrameEvaluator::create(badFps, referenceMask(), fastOptions()).ok());

  FrameEvaluatorOptions badOptions = fastOptions();
  badOptions.checkpointInterval = -1;
  EXPECT_FALSE(FrameEvaluator::create(smileScene(), referenceMask(), badOptions).ok());

  FrameEvaluator ok = makeEvaluator(smileScene());
  Expected<FrameResult> before = ok.evaluate(0);
  ASSERT_FALSE(before.ok());
  EXPECT_THAT(before.error().message, HasSubstr("before the scene's first frame 1"));
  EXPECT_EQ(ok.simulatedFrame(), 0);  // nothing was simulated
  EXPECT_TRUE(ok.evaluate(20).ok());  // past the end: the curves extrapolate
}

TEST(FrameEvaluator, TheDemoSceneWalksThroughThePapersExpressions) {
  const std::filesystem::path path =
      std::filesystem::path(MIMIC_SOURCE_DIR) / "data/scenes/demo.mimic";
  Expected<Scene> scene = loadScene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const WrinkleMask mask = referenceMask();
  // The timing of tools/scenes/make_demo_scene.py: 0.5 s of neutral, then each expression
  // reached in 0.45 s and held 0.8 s.
  const std::vector<std::string> sequence = {"disgust",     "surprise",   "happiness_1",
                                             "happiness_2", "scepticism", "really"};
  for (size_t i = 0; i < sequence.size(); ++i) {
    const double held = 0.5 + 1.25 * double(i) + 0.45 + 0.4;  // mid-hold
    const ChannelValues v = evaluateChannels(*scene, held);
    const Expression* e = mask.findExpression(sequence[i]);
    ASSERT_NE(e, nullptr) << sequence[i];
    for (const FacialAction& a : mask.actions) {
      double w = 0.0;
      for (const auto& [id, amount] : e->amplitudes)
        if (id == a.id) w = amount;
      const auto got = v.actions.find(a.id);
      const double g = got == v.actions.end() ? 0.0 : got->second;
      EXPECT_NEAR(g, w, 1e-12) << sequence[i] << " " << a.id;
    }
  }
  EXPECT_NEAR(evaluateChannels(*scene, scene->frameTime(scene->frameStart)).age, 30.0, 0.2);
  EXPECT_NEAR(evaluateChannels(*scene, scene->frameTime(scene->frameEnd)).age, 70.0, 1e-9);
  EXPECT_TRUE(FrameEvaluator::create(*scene, mask, fastOptions()).ok());
}

}  // namespace
}  // namespace mimic
