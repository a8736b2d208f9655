// ViewerDocument: the viewer's edits and their undo, without GL.
#include "mimic/viewer/viewer_document.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

ViewerDocument makeDocument(Scene scene = {}) {
  Expected<ViewerDocument> doc = ViewerDocument::create(std::move(scene), referenceMask());
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  return std::move(*doc);
}

size_t actionIndex(const ViewerDocument& doc, const std::string& id) {
  for (size_t i = 0; i < doc.mask().actions.size(); ++i)
    if (doc.mask().actions[i].id == id) return i;
  ADD_FAILURE() << "no action " << id;
  return 0;
}

const ChannelTarget kZygL{ChannelKind::Action, "zygomatic_major_l"};

TEST(ViewerDocument, StartsAtRestWithTheMasksEmphasis) {
  ViewerDocument doc = makeDocument();
  EXPECT_EQ(doc.pose().amplitudes.size(), doc.mask().actions.size());
  for (double a : doc.pose().amplitudes) EXPECT_EQ(a, 0.0);
  ASSERT_EQ(doc.pose().emphasis.size(), doc.mask().wrinkles.size());
  for (size_t i = 0; i < doc.mask().wrinkles.size(); ++i)
    EXPECT_EQ(doc.pose().emphasis[i], doc.mask().wrinkles[i].emphasis);
  EXPECT_EQ(doc.pose().age, doc.scene().skin.age);
  EXPECT_FALSE(doc.isDirty());
  EXPECT_FALSE(doc.canUndo());
  EXPECT_TRUE(doc.changedTargets().empty());
}

TEST(ViewerDocument, SliderUndoRedo) {
  ViewerDocument doc = makeDocument();
  const Pose before = doc.pose();
  const uint64_t revision = doc.poseRevision();
  ASSERT_TRUE(doc.setAmplitude("zygomatic_major_l", 0.8).ok());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "zygomatic_major_l")], 0.8);
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "zygomatic_major_r")], 0.0);
  EXPECT_NE(doc.poseRevision(), revision);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose(), before);
  ASSERT_TRUE(doc.redo());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "zygomatic_major_l")], 0.8);
  // A slider pose is not part of the scene file until keyed.
  EXPECT_FALSE(doc.isDirty());
}

TEST(ViewerDocument, LinkedSliderSetsTheOtherSideOfTheSameAction) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.setAmplitude("frontalis_inner_l", 0.5, true).ok());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "frontalis_inner_r")], 0.5);
  // The same muscle's other action is not its mirror.
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "frontalis_outer_r")], 0.0);
  EXPECT_EQ(doc.mirrorAction(actionIndex(doc, "frontalis_inner_l")),
            actionIndex(doc, "frontalis_inner_r"));
  EXPECT_FALSE(doc.mirrorAction(actionIndex(doc, "procerus")).has_value());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "frontalis_inner_r")], 0.0);
}

TEST(ViewerDocument, ADragIsOneUndoEntry) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.setAmplitude("procerus", 0.1).ok());
  ASSERT_TRUE(doc.setAmplitude("jaw_open", 0.2, false, false).ok());
  ASSERT_TRUE(doc.setAmplitude("jaw_open", 0.4, false, true).ok());
  ASSERT_TRUE(doc.setAmplitude("jaw_open", 0.6, false, true).ok());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "jaw_open")], 0.6);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "jaw_open")], 0.0);
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "procerus")], 0.1);
}

TEST(ViewerDocument, RefusesBadValuesAndChangesNothing) {
  ViewerDocument doc = makeDocument();
  const Pose before = doc.pose();
  Status st = doc.setAmplitude("no_such_action", 0.5);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("no_such_action"), std::string::npos);
  EXPECT_FALSE(doc.setAmplitude("jaw_open", 2.5).ok());
  EXPECT_FALSE(doc.setAmplitude("jaw_open", -0.1).ok());
  EXPECT_FALSE(doc.setAmplitude("jaw_open", std::nan("")).ok());
  EXPECT_FALSE(doc.setAge(-1.0).ok());
  EXPECT_FALSE(doc.setEmphasis("forehead_1", 11.0).ok());
  EXPECT_FALSE(doc.setEmphasis("nope", 1.0).ok());
  st = doc.applyPreset("grin");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("surprise"), std::string::npos) << "lists the known presets";
  EXPECT_EQ(doc.pose(), before);
  EXPECT_FALSE(doc.canUndo());
}

TEST(ViewerDocument, PresetSetsTheMasksAmplitudes) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.setAmplitude("jaw_clench", 1.0).ok());
  ASSERT_TRUE(doc.applyPreset("surprise").ok());
  const Expression* e = doc.mask().findExpression("surprise");
  ASSERT_NE(e, nullptr);
  std::vector<double> expected(doc.mask().actions.size(), 0.0);
  for (const auto& [id, a] : e->amplitudes) expected[actionIndex(doc, id)] = a;
  EXPECT_EQ(doc.pose().amplitudes, expected);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "jaw_clench")], 1.0);
}

TEST(ViewerDocument, AgeWithoutAChannelIsTheScenesSkinAge) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.setAge(62.0).ok());
  EXPECT_EQ(doc.scene().skin.age, 62.0);
  EXPECT_TRUE(doc.isDirty());
  EXPECT_TRUE(doc.changedTargets().empty());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene().skin.age, Scene{}.skin.age);
  EXPECT_FALSE(doc.isDirty());
}

TEST(ViewerDocument, KeyChangedKeysEveryChangedSliderAtThePlayhead) {
  ViewerDocument doc = makeDocument();
  EXPECT_FALSE(doc.keyChanged().ok()) << "nothing changed yet";
  doc.setFrame(10);
  ASSERT_TRUE(doc.setAmplitude("zygomatic_major_l", 0.7, true).ok());
  ASSERT_TRUE(doc.setEmphasis("forehead_1", 2.0).ok());
  const std::vector<ChannelTarget> changed = doc.changedTargets();
  ASSERT_EQ(changed.size(), 3u);
  ASSERT_TRUE(doc.keyChanged().ok());
  ASSERT_EQ(doc.scene().channels.size(), 3u);
  for (const Channel& c : doc.scene().channels) {
    ASSERT_EQ(c.curve.keys.size(), 1u);
    EXPECT_EQ(c.curve.keys[0].time, 10.0 / doc.scene().fps);
  }
  EXPECT_EQ(doc.scene().findChannel(kZygL)->curve.keys[0].value, 0.7);
  EXPECT_EQ(doc.scene().findChannel({ChannelKind::Emphasis, "forehead_1"})->curve.keys[0].value,
            2.0);
  EXPECT_TRUE(doc.changedTargets().empty());
  EXPECT_TRUE(doc.isDirty());
  // One undo entry removes all three channels.
  ASSERT_TRUE(doc.undo());
  EXPECT_TRUE(doc.scene().channels.empty());
  EXPECT_FALSE(doc.isDirty());
  ASSERT_TRUE(doc.redo());
  EXPECT_EQ(doc.scene().channels.size(), 3u);
}

TEST(ViewerDocument, ThePlayheadSetsKeyedTargetsOnly) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.insertKey(kZygL, 24.0 / 24.0, 0.0).ok());
  ASSERT_TRUE(doc.insertKey(kZygL, 48.0 / 24.0, 1.0).ok());
  ASSERT_TRUE(doc.setInterpolation(kZygL, {0}, Interpolation::Linear).ok());
  ASSERT_TRUE(doc.setAmplitude("procerus", 0.3).ok());  // unkeyed: stays
  doc.setFrame(36);
  EXPECT_NEAR(doc.pose().amplitudes[actionIndex(doc, "zygomatic_major_l")], 0.5, 1e-12);
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "procerus")], 0.3);
  doc.setFrame(60);
  EXPECT_EQ(doc.pose().amplitudes[actionIndex(doc, "zygomatic_major_l")], 1.0);
}

TEST(ViewerDocument, MoveKeysSnapsToFramesAndUndoIsExact) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.insertKey(kZygL, 1.0, 0.2).ok());
  ASSERT_TRUE(doc.insertKey(kZygL, 2.0, 0.6).ok());
  const Scene before = doc.scene();
  // 0.3 frames more than 5 frames: lands on frame 24 + 5.
  ASSERT_TRUE(doc.moveKeys(kZygL, {0}, 5.3 / 24.0, 0.1).ok());
  const Key& k = doc.scene().findChannel(kZygL)->curve.keys[0];
  EXPECT_DOUBLE_EQ(k.time * 24.0, 29.0);
  EXPECT_DOUBLE_EQ(k.value, 0.3);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before);
  EXPECT_FALSE(doc.moveKeys(kZygL, {7}, 1.0, 0.0).ok());
  EXPECT_FALSE(doc.moveKeys({ChannelKind::Age, ""}, {0}, 1.0, 0.0).ok());
}

TEST(ViewerDocument, DeletingTheLastKeyRemovesTheChannelAndUndoPutsItBack) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.insertKey({ChannelKind::Age, ""}, 1.0, 40.0).ok());
  ASSERT_TRUE(doc.insertKey(kZygL, 1.0, 0.5).ok());
  const Scene before = doc.scene();
  ASSERT_TRUE(doc.deleteKeys({ChannelKind::Age, ""}, {0}).ok());
  EXPECT_EQ(doc.scene().channels.size(), 1u);
  EXPECT_EQ(doc.scene().findChannel({ChannelKind::Age, ""}), nullptr);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before) << "the channel is back in its place";
  EXPECT_FALSE(doc.deleteKeys(kZygL, {3}).ok());
  EXPECT_EQ(doc.scene(), before);
}

TEST(ViewerDocument, SavedSceneReloadsIdentically) {
  ViewerDocument doc = makeDocument();
  ASSERT_TRUE(doc.applyPreset("happiness_1").ok());
  doc.setFrame(12);
  ASSERT_TRUE(doc.keyChanged().ok());
  ASSERT_TRUE(doc.setAge(55.0).ok());
  ASSERT_TRUE(doc.setFrameRange(1, 48).ok());
  EXPECT_FALSE(doc.save().ok()) << "untitled: needs save-as";
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("viewer_doc_" + std::to_string(getpid()) + ".mimic");
  ASSERT_TRUE(doc.saveAs(path).ok());
  EXPECT_FALSE(doc.isDirty());
  EXPECT_EQ(doc.path(), path);
  Expected<ViewerDocument> again = ViewerDocument::open(path);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->scene(), doc.scene());
  std::filesystem::remove(path);
}

TEST(ViewerDocument, OpenReportsTheBadFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("viewer_bad_" + std::to_string(getpid()) + ".mimic");
  {
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("{\"format\": \"mimic-scene\", \"version\": 1, \"fps\": -3}", f);
    std::fclose(f);
  }
  Expected<ViewerDocument> doc = ViewerDocument::open(path);
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.error().message.find(path.string()), std::string::npos) << doc.error().message;
  std::filesystem::remove(path);
  EXPECT_FALSE(ViewerDocument::open("/nonexistent/x.mimic").ok());
}

TEST(ViewerDocument, RefusesChannelsOfUnknownTargets) {
  Scene scene;
  Channel c;
  c.target = {ChannelKind::Action, "wiggle_ears"};
  Key k;
  k.time = 0.0;
  k.value = 1.0;
  c.curve.keys.push_back(k);
  updateDerivedHandles(c.curve);
  scene.channels.push_back(c);
  Expected<ViewerDocument> doc = ViewerDocument::create(scene, referenceMask());
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.error().message.find("wiggle_ears"), std::string::npos) << doc.error().message;
}

}  // namespace
}  // namespace mimic
