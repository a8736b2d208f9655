// The curve editor without GL: CurveView's geometry (mapping, framing, hit tests, snapping),
// CurveEditor's edits against the core's curve commands applied independently, undo, saving,
// and PlaybackClock's real-time stepping under an injected clock.
#include "mimic/viewer/curve_editor.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "mimic/mask/mask_io.h"
#include "mimic/viewer/curve_view.h"
#include "mimic/viewer/playback_clock.h"

namespace mimic {
namespace {

const ChannelTarget kJaw{ChannelKind::Action, "jaw_open"};
const ChannelTarget kAge{ChannelKind::Age, ""};
const ChannelTarget kProcerus{ChannelKind::Action, "procerus"};

Curve curveOf(std::vector<std::pair<double, double>> frameValues, double fps) {
  Curve c;
  for (auto [f, v] : frameValues) {
    Expected<size_t> k = insertKeyInPlace(c, f / fps, v);
    EXPECT_TRUE(k.ok());
  }
  return c;
}

// Jaw: keys at frames 1, 10, 20, 30; age: keys at frames 5 and 25.
ViewerDocument makeDocument() {
  Scene scene;
  scene.channels.push_back({kJaw, curveOf({{1, 0.0}, {10, 0.8}, {20, 0.3}, {30, 0.0}}, 24.0)});
  scene.channels.push_back({kAge, curveOf({{5, 30.0}, {25, 60.0}}, 24.0)});
  Expected<ViewerDocument> doc = ViewerDocument::create(std::move(scene), referenceMask());
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  return std::move(*doc);
}

const Curve& curveIn(const ViewerDocument& doc, const ChannelTarget& t) {
  const Channel* c = doc.scene().findChannel(t);
  EXPECT_NE(c, nullptr) << toString(t);
  return c->curve;
}

// ---------------------------------------------------------------------------------------------
// CurveView

TEST(CurveView, MapsCornersAndRoundTrips) {
  const CurveView v({100.0f, 50.0f, 400.0f, 200.0f}, {1.0, 3.0, -1.0, 1.0});
  // Top left is (t0, v1), bottom right (t1, v0): values grow upward.
  EXPECT_FLOAT_EQ(v.toPixel({1.0, 1.0}).x, 100.0f);
  EXPECT_FLOAT_EQ(v.toPixel({1.0, 1.0}).y, 50.0f);
  EXPECT_FLOAT_EQ(v.toPixel({3.0, -1.0}).x, 500.0f);
  EXPECT_FLOAT_EQ(v.toPixel({3.0, -1.0}).y, 250.0f);
  EXPECT_FLOAT_EQ(v.toPixel({2.0, 0.0}).x, 300.0f);
  EXPECT_FLOAT_EQ(v.toPixel({2.0, 0.0}).y, 150.0f);
  EXPECT_DOUBLE_EQ(v.timePerPixel(), 2.0 / 400.0);
  EXPECT_DOUBLE_EQ(v.valuePerPixel(), 2.0 / 200.0);
  for (glm::vec2 p : {glm::vec2(100, 50), glm::vec2(123.5f, 77.25f), glm::vec2(480, 240)}) {
    const glm::vec2 back = v.toPixel(v.toCurve(p));
    EXPECT_NEAR(back.x, p.x, 1e-3);
    EXPECT_NEAR(back.y, p.y, 1e-3);
  }
  const glm::dvec2 d = v.deltaToCurve({10.0f, 10.0f});
  EXPECT_DOUBLE_EQ(d.x, 0.05);
  EXPECT_DOUBLE_EQ(d.y, -0.1) << "down on screen is a lower value";
}

TEST(CurveView, ZoomKeepsThePointUnderTheCursorAndPanFollowsTheDrag) {
  CurveView v({0.0f, 0.0f, 200.0f, 100.0f}, {0.0, 4.0, 0.0, 1.0});
  const glm::vec2 cursor(50.0f, 25.0f);
  const glm::dvec2 under = v.toCurve(cursor);
  v.zoom(2.0, 4.0, cursor);
  EXPECT_NEAR(v.range().t1 - v.range().t0, 2.0, 1e-12);
  EXPECT_NEAR(v.range().v1 - v.range().v0, 0.25, 1e-12);
  const glm::dvec2 still = v.toCurve(cursor);
  EXPECT_NEAR(still.x, under.x, 1e-9);
  EXPECT_NEAR(still.y, under.y, 1e-9);
  // Pan: what was under the cursor is now 30 px right and 10 px down of it.
  const glm::dvec2 before = v.toCurve(cursor);
  v.pan({30.0f, 10.0f});
  const glm::vec2 moved = v.toPixel(before);
  EXPECT_NEAR(moved.x, cursor.x + 30.0f, 1e-3);
  EXPECT_NEAR(moved.y, cursor.y + 10.0f, 1e-3);
}

TEST(CurveView, FramingContainsThePointsWithPaddingAndMinimumSpans) {
  const std::vector<glm::dvec2> pts = {{1.0, 0.2}, {3.0, -0.4}, {2.0, 0.6}};
  const CurveRange r = frameRange(pts, 0.1, 0.01, 0.1, {});
  EXPECT_DOUBLE_EQ(r.t0, 1.0 - 0.2);
  EXPECT_DOUBLE_EQ(r.t1, 3.0 + 0.2);
  EXPECT_NEAR(r.v0, -0.4 - 0.1, 1e-15);
  EXPECT_NEAR(r.v1, 0.6 + 0.1, 1e-15);
  // One point: the minimum spans, centred on it.
  const CurveRange one = frameRange({{2.0, 5.0}}, 0.5, 2.0, 0.1, {});
  EXPECT_DOUBLE_EQ(one.t0, 1.75);
  EXPECT_DOUBLE_EQ(one.t1, 2.25);
  EXPECT_DOUBLE_EQ(one.v0, 4.0);
  EXPECT_DOUBLE_EQ(one.v1, 6.0);
  const CurveRange fallback{-1.0, 1.0, 3.0, 4.0};
  EXPECT_EQ(frameRange({}, 0.5, 2.0, 0.1, fallback), fallback);
}

TEST(CurveView, BoxSelectPicksExactlyTheKeysInside) {
  // Random keys on two curves against a direct test of each key's pixel in the box.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Curve a, b;
  for (int f = 0; f < 40; ++f) {
    ASSERT_TRUE(insertKeyInPlace(a, f / 24.0, value(rng)).ok());
    ASSERT_TRUE(insertKeyInPlace(b, (f + 0.5) / 24.0, value(rng)).ok());
  }
  const std::vector<const Curve*> curves = {&a, nullptr, &b};
  const CurveView v({10.0f, 20.0f, 600.0f, 300.0f}, {-0.1, 1.8, -1.2, 1.2});
  const glm::vec2 c0(400.0f, 60.0f), c1(150.0f, 250.0f);  // any corner order
  const std::vector<KeyRef> inside = keysInBox(v, curves, c0, c1);
  std::vector<KeyRef> expected;
  for (size_t c : {size_t(0), size_t(2)})
    for (size_t k = 0; k < curves[c]->keys.size(); ++k) {
      const Key& key = curves[c]->keys[k];
      const float x = 10.0f + float((key.time + 0.1) / 1.9 * 600.0);
      const float y = 20.0f + 300.0f - float((key.value + 1.2) / 2.4 * 300.0);
      if (x >= 150.0f && x <= 400.0f && y >= 60.0f && y <= 250.0f) expected.push_back({c, k});
    }
  EXPECT_EQ(inside, expected);
  EXPECT_GT(inside.size(), 5u);
  EXPECT_LT(inside.size(), 60u);
  // A box exactly on one key picks it (edges are inside).
  const glm::vec2 p = v.toPixel({a.keys[3].time, a.keys[3].value});
  EXPECT_EQ(keysInBox(v, {&a}, p, p), (std::vector<KeyRef>{{0, 3}}));
}

TEST(CurveView, PicksTheNearestKeyAndOnlyShownHandlesOfSelectedKeys) {
  Curve c = curveOf({{0, 0.0}, {10, 1.0}, {20, 0.0}}, 10.0);
  c.keys[1].interpolation = Interpolation::Linear;  // key 1's right handle is not shown
  const CurveView v({0.0f, 0.0f, 300.0f, 100.0f}, {-0.5, 2.5, -0.5, 1.5});
  const glm::vec2 k1 = v.toPixel({1.0, 1.0});
  std::optional<CurvePick> p = pickKey(v, {&c}, k1 + glm::vec2(3.0f, -2.0f), 7.5f);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->ref, (KeyRef{0, 1}));
  EXPECT_NEAR(p->distance, std::hypot(3.0f, 2.0f), 1e-4);
  EXPECT_FALSE(pickKey(v, {&c}, k1 + glm::vec2(9.0f, 0.0f), 7.5f));
  // Handles: only of selected keys.
  const glm::vec2 left = v.toPixel(c.keys[1].left);
  EXPECT_FALSE(pickHandle(v, {&c}, {}, left, 5.0f));
  p = pickHandle(v, {&c}, {{0, 1}}, left, 5.0f);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->part, CurvePart::LeftHandle);
  EXPECT_TRUE(handleShown(c, 1, HandleSide::Left));
  EXPECT_FALSE(handleShown(c, 1, HandleSide::Right));
  EXPECT_FALSE(pickHandle(v, {&c}, {{0, 1}}, v.toPixel(c.keys[1].right), 2.0f));
  EXPECT_FALSE(handleShown(c, 2, HandleSide::Left)) << "the segment 1-2 is linear";
}

TEST(CurveView, SnapsToWholeFrames) {
  EXPECT_DOUBLE_EQ(snapToFrame(0.51 / 24.0 * 24.0 / 24.0, 24.0), 1.0 / 24.0);
  EXPECT_DOUBLE_EQ(snapToFrame(10.49 / 24.0, 24.0), 10.0 / 24.0);
  EXPECT_DOUBLE_EQ(snapToFrame(-2.6 / 30.0, 30.0), -3.0 / 30.0);
}

// ---------------------------------------------------------------------------------------------
// CurveEditor

TEST(CurveEditor, SelectionClickShiftClickAllNoneAndPrune) {
  ViewerDocument doc = makeDocument();
  CurveEditor e;
  e.show({kJaw, kAge});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10}, SelectMode::Replace).ok());
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 1}}));
  ASSERT_TRUE(e.selectFrames(doc, kAge, {25}, SelectMode::Toggle).ok());
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 1}, {1, 1}}));
  EXPECT_EQ(e.activeKey(), (KeyRef{1, 1})) << "the last clicked";
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10}, SelectMode::Toggle).ok());
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{1, 1}})) << "Shift+click again deselects";
  e.selectAll(doc);
  EXPECT_EQ(e.selection().size(), 6u);
  e.selectNone();
  EXPECT_TRUE(e.selection().empty());
  EXPECT_FALSE(e.selectFrames(doc, kJaw, {11}, SelectMode::Replace).ok()) << "no key at 11";
  EXPECT_FALSE(e.selectFrames(doc, kProcerus, {1}, SelectMode::Replace).ok()) << "not shown";
  // Hiding a channel drops its keys from the selection and renumbers the others.
  e.selectAll(doc);
  e.toggleShown(kJaw);
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 0}, {0, 1}}));
  // Keys renumbered by edits the editor did not make stay selected: an insert before the
  // selected key, then its undo.
  e.show({kJaw});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {20}, SelectMode::Replace).ok());
  e.prune(doc);
  ASSERT_TRUE(doc.insertKey(kJaw, 5 / 24.0, 0.5).ok());
  e.prune(doc);
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 3}}));
  EXPECT_EQ(e.activeKey(), (KeyRef{0, 3}));
  ASSERT_TRUE(doc.undo());
  e.prune(doc);
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 2}}));
  // An undo that removes keys: prune drops them.
  e.show({kJaw});
  ASSERT_TRUE(doc.insertKey(kJaw, 40 / 24.0, 0.5).ok());
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {40}, SelectMode::Replace).ok());
  ASSERT_TRUE(doc.undo());
  e.prune(doc);
  EXPECT_TRUE(e.selection().empty());
}

TEST(CurveEditor, MovingASelectionAcrossChannelsIsTheCoreMoveAndOneUndo) {
  ViewerDocument doc = makeDocument();
  const Scene before = doc.scene();
  CurveEditor e;
  e.show({kJaw, kAge});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10, 20}, SelectMode::Replace).ok());
  ASSERT_TRUE(e.selectFrames(doc, kAge, {25}, SelectMode::Add).ok());
  // 2.4 frames: the earliest selected key (frame 10) snaps to frame 12.
  const double raw = 2.4 / 24.0;
  const double dt = e.snappedOffset(doc, raw);
  EXPECT_DOUBLE_EQ(curveIn(doc, kJaw).keys[1].time + dt, 12.0 / 24.0);
  ASSERT_TRUE(e.moveSelection(doc, raw, 0.05).ok());
  Curve jaw = before.channels[0].curve, age = before.channels[1].curve;
  ASSERT_TRUE(moveKeys({1, 2}, dt, 0.05)->apply(jaw).ok());
  ASSERT_TRUE(moveKeys({1}, dt, 0.05)->apply(age).ok());
  EXPECT_EQ(curveIn(doc, kJaw), jaw);
  EXPECT_EQ(curveIn(doc, kAge), age);
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 1}, {0, 2}, {1, 1}})) << "still selected";
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before) << "one undo entry restores both channels bit for bit";
  EXPECT_FALSE(doc.canUndo());
  ASSERT_TRUE(doc.redo());
  EXPECT_EQ(curveIn(doc, kJaw), jaw);
}

TEST(CurveEditor, MovedKeysPastTheirNeighboursStaySelected) {
  ViewerDocument doc = makeDocument();
  CurveEditor e;
  e.show({kJaw});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10}, SelectMode::Replace).ok());
  ASSERT_TRUE(e.moveSelection(doc, 15.0 / 24.0, 0.0).ok());  // past frame 20
  ASSERT_EQ(e.selection().size(), 1u);
  EXPECT_DOUBLE_EQ(curveIn(doc, kJaw).keys[e.selection()[0].key].time * 24.0, 25.0);
  EXPECT_EQ(e.selection()[0].key, 2u) << "it traded places with the key at 20";
}

TEST(CurveEditor, NumericEntryIsTheCoreMoveAndInsert) {
  ViewerDocument doc = makeDocument();
  const Curve original = curveIn(doc, kJaw);
  CurveEditor e;
  e.show({kJaw});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {20}, SelectMode::Replace).ok());
  ASSERT_TRUE(e.setKeyFrame(doc, 17.0).ok());
  Curve expected = original;
  ASSERT_TRUE(moveKeys({2}, 17.0 / 24.0 - original.keys[2].time, 0.0)->apply(expected).ok());
  EXPECT_EQ(curveIn(doc, kJaw), expected);
  EXPECT_NEAR(curveIn(doc, kJaw).keys[2].time * 24.0, 17.0, 1e-12);
  ASSERT_TRUE(e.setKeyValue(doc, 0.45).ok());
  ASSERT_TRUE(insertKey(expected.keys[2].time, 0.45)->apply(expected).ok());
  EXPECT_EQ(curveIn(doc, kJaw), expected);
  EXPECT_EQ(curveIn(doc, kJaw).keys[2].value, 0.45) << "exactly the number typed";
  ASSERT_TRUE(doc.undo());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(curveIn(doc, kJaw), original);
  e.selectNone();
  const Scene unchanged = doc.scene();
  EXPECT_FALSE(e.setKeyFrame(doc, 3.0).ok());
  EXPECT_FALSE(e.setKeyValue(doc, std::nan("")).ok());
  EXPECT_EQ(doc.scene(), unchanged);
}

TEST(CurveEditor, HandleTypesAndHandleDragsAreTheCoreCommands) {
  ViewerDocument doc = makeDocument();
  const Curve original = curveIn(doc, kJaw);
  CurveEditor e;
  e.show({kJaw});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10, 20}, SelectMode::Replace).ok());
  Curve expected = original;
  for (HandleType t : {HandleType::Free, HandleType::Aligned, HandleType::Vector, HandleType::Auto,
                       HandleType::AutoClamped}) {
    ASSERT_TRUE(e.setHandleType(doc, HandleSides::Both, t).ok());
    ASSERT_TRUE(setHandleType({1, 2}, HandleSides::Both, t)->apply(expected).ok());
    EXPECT_EQ(curveIn(doc, kJaw), expected) << toString(t);
    EXPECT_EQ(curveIn(doc, kJaw).keys[1].leftType, t);
  }
  ASSERT_TRUE(e.setHandleType(doc, HandleSides::Left, HandleType::Vector).ok());
  ASSERT_TRUE(setHandleType({1, 2}, HandleSides::Left, HandleType::Vector)->apply(expected).ok());
  EXPECT_EQ(curveIn(doc, kJaw), expected);
  // Dragging the right handle of the key at frame 10 up: its auto-clamped side becomes
  // aligned, as the core command makes it.
  const glm::dvec2 to = curveIn(doc, kJaw).keys[1].right + glm::dvec2(0.02, 0.3);
  ASSERT_TRUE(e.moveHandle(doc, {0, 1}, HandleSide::Right, to).ok());
  ASSERT_TRUE(setHandlePosition(1, HandleSide::Right, to)->apply(expected).ok());
  EXPECT_EQ(curveIn(doc, kJaw), expected);
  EXPECT_EQ(curveIn(doc, kJaw).keys[1].rightType, HandleType::Aligned);
  // Aligned opposite a vector handle: the dragged side lines up with it through the key.
  const Key& k1 = curveIn(doc, kJaw).keys[1];
  const glm::dvec2 r = k1.right - glm::dvec2(k1.time, k1.value);
  const glm::dvec2 l = glm::dvec2(k1.time, k1.value) - k1.left;
  EXPECT_NEAR(r.x * l.y - r.y * l.x, 0.0, 1e-12);
  EXPECT_GT(r.x, 0.0);
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(doc.undo());
  EXPECT_EQ(curveIn(doc, kJaw), original);
}

TEST(CurveEditor, CopyPasteWithAnOffsetIsTheCorePasteAcrossChannels) {
  ViewerDocument doc = makeDocument();
  const Scene before = doc.scene();
  CurveEditor e;
  e.show({kJaw, kAge});
  EXPECT_FALSE(e.paste(doc, 1.0).ok()) << "nothing copied";
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10, 20}, SelectMode::Replace).ok());
  ASSERT_TRUE(e.selectFrames(doc, kAge, {5}, SelectMode::Add).ok());
  ASSERT_TRUE(e.copy(doc).ok());
  // The earliest copied key (age, frame 5) lands at frame 40.
  ASSERT_TRUE(e.paste(doc, 40.0 / 24.0).ok());
  const double offset = 40.0 / 24.0 - before.channels[1].curve.keys[0].time;
  Curve jaw = before.channels[0].curve, age = before.channels[1].curve;
  ASSERT_TRUE(pasteKeys(*copyKeys(jaw, {1, 2}), offset)->apply(jaw).ok());
  ASSERT_TRUE(pasteKeys(*copyKeys(age, {0}), offset)->apply(age).ok());
  EXPECT_EQ(curveIn(doc, kJaw), jaw);
  EXPECT_EQ(curveIn(doc, kAge), age);
  EXPECT_EQ(curveIn(doc, kJaw).keys.size(), 6u);
  EXPECT_NEAR(curveIn(doc, kJaw).keys[4].time * 24.0, 45.0, 1e-9) << "10 + 35";
  EXPECT_EQ(e.selection(), (std::vector<KeyRef>{{0, 4}, {0, 5}, {1, 2}})) << "the pasted keys";
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before);
  // Pasting into a channel deleted since the copy creates it again.
  e.show({kAge});
  e.selectAll(doc);
  ASSERT_TRUE(e.copy(doc).ok());
  ASSERT_TRUE(e.deleteSelection(doc).ok());
  EXPECT_EQ(doc.scene().findChannel(kAge), nullptr);
  ASSERT_TRUE(e.paste(doc, 5.0 / 24.0).ok());
  EXPECT_EQ(curveIn(doc, kAge), before.channels[1].curve) << "pasted at its own place";
}

TEST(CurveEditor, ExtrapolationOfTheShownChannelsIsTheCoreCommand) {
  ViewerDocument doc = makeDocument();
  const Scene before = doc.scene();
  CurveEditor e;
  e.show({kJaw, kAge, kProcerus});  // procerus has no keys: skipped
  ASSERT_TRUE(e.setExtrapolation(doc, Extrapolation::Cyclic).ok());
  Curve jaw = before.channels[0].curve, age = before.channels[1].curve;
  ASSERT_TRUE(setExtrapolation(Extrapolation::Cyclic)->apply(jaw).ok());
  ASSERT_TRUE(setExtrapolation(Extrapolation::Cyclic)->apply(age).ok());
  EXPECT_EQ(curveIn(doc, kJaw), jaw);
  EXPECT_EQ(curveIn(doc, kAge), age);
  EXPECT_EQ(doc.scene().findChannel(kProcerus), nullptr);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before);
  e.show({kProcerus});
  EXPECT_FALSE(e.setExtrapolation(doc, Extrapolation::Linear).ok());
  EXPECT_EQ(doc.scene(), before);
}

TEST(CurveEditor, DeleteAcrossChannelsIsOneUndo) {
  ViewerDocument doc = makeDocument();
  const Scene before = doc.scene();
  CurveEditor e;
  e.show({kJaw, kAge});
  EXPECT_FALSE(e.deleteSelection(doc).ok());
  ASSERT_TRUE(e.run(doc, CurveShortcut::SelectAll).ok());
  ASSERT_TRUE(e.run(doc, CurveShortcut::Delete).ok());
  EXPECT_TRUE(doc.scene().channels.empty());
  EXPECT_TRUE(e.selection().empty());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.scene(), before);
}

TEST(CurveEditor, FramingContainsEveryKey) {
  ViewerDocument doc = makeDocument();
  CurveEditor e;
  e.show({kJaw, kAge});
  e.frameAll(doc);
  const CurveView v({0.0f, 0.0f, 500.0f, 150.0f}, e.range());
  for (const Curve* c : e.curves(doc))
    for (const Key& k : c->keys) EXPECT_TRUE(v.plot().contains(v.toPixel({k.time, k.value})));
  EXPECT_LE(e.range().v0, 0.0);
  EXPECT_GE(e.range().v1, 60.0);
  // Frame selected: the jaw's key at 10 and its handles, tighter than all.
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {10}, SelectMode::Replace).ok());
  e.frameSelected(doc);
  const Key& k = curveIn(doc, kJaw).keys[1];
  for (glm::dvec2 p : {glm::dvec2(k.time, k.value), k.left, k.right}) {
    EXPECT_GE(p.x, e.range().t0);
    EXPECT_LE(p.x, e.range().t1);
    EXPECT_GE(p.y, e.range().v0);
    EXPECT_LE(p.y, e.range().v1);
  }
  EXPECT_LT(e.range().v1 - e.range().v0, 1.0);
  EXPECT_NEAR(e.range().t1 - e.range().t0, 10.0 / 24.0, 1e-12) << "at least ten frames wide";
  // Nothing shown: the scene's frame range.
  e.show({});
  e.frameAll(doc);
  EXPECT_DOUBLE_EQ(e.range().t0, (doc.scene().frameStart - 1) / 24.0);
  EXPECT_DOUBLE_EQ(e.range().t1, (doc.scene().frameEnd + 1) / 24.0);
}

TEST(CurveEditor, EditedCurvesSaveAndReload) {
  ViewerDocument doc = makeDocument();
  CurveEditor e;
  e.show({kJaw, kAge});
  ASSERT_TRUE(e.selectFrames(doc, kJaw, {20}, SelectMode::Replace).ok());
  ASSERT_TRUE(e.setHandleType(doc, HandleSides::Both, HandleType::Free).ok());
  ASSERT_TRUE(e.moveHandle(doc, {0, 2}, HandleSide::Left, {18.0 / 24.0, 0.9}).ok());
  ASSERT_TRUE(e.copy(doc).ok());
  ASSERT_TRUE(e.paste(doc, 50.0 / 24.0).ok());
  ASSERT_TRUE(e.moveSelection(doc, 1.0 / 24.0, -0.1).ok());
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("curve_editor_" + std::to_string(getpid()) + ".mimic");
  ASSERT_TRUE(doc.saveAs(path).ok());
  Expected<Scene> loaded = loadScene(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(*loaded, doc.scene());
  EXPECT_EQ(loaded->findChannel(kJaw)->curve.keys[2].leftType, HandleType::Free);
}

// ---------------------------------------------------------------------------------------------
// PlaybackClock: an injected clock.

TEST(PlaybackClock, AdvancesByWallClockAndCountsDroppedFrames) {
  PlaybackClock clock;
  clock.start();
  // One scene frame per displayed frame: every frame shown.
  for (int i = 0; i < 24; ++i) EXPECT_EQ(clock.advance(1.0 / 24.0, 24.0), 1);
  EXPECT_EQ(clock.advanced(), 24);
  EXPECT_EQ(clock.dropped(), 0);
  // A slow machine: 0.125 s a displayed frame is 3 scene frames each, 2 of them dropped.
  clock.start();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(clock.advance(0.125, 24.0), 3);
  EXPECT_EQ(clock.advanced(), 24) << "one second of scene in one second";
  EXPECT_EQ(clock.shown(), 8);
  EXPECT_EQ(clock.dropped(), 16);
  // Fast displays carry the fraction: 100 Hz for one second is 24 frames.
  clock.start();
  int total = 0;
  for (int i = 0; i < 100; ++i) total += clock.advance(0.01, 24.0);
  EXPECT_EQ(total, 24);
  EXPECT_EQ(clock.dropped(), 0);
  // Irregular frames: the sum, floored.
  clock.start();
  total = 0;
  for (double e : {0.3, 0.01, 0.0, 0.7, 0.05, 1.3}) total += clock.advance(e, 30.0);
  EXPECT_EQ(total, int(std::floor(2.36 * 30.0 + 1e-9)));
}

}  // namespace
}  // namespace mimic
