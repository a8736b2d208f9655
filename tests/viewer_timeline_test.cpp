// The timeline's curve editor in the offscreen viewer, through ImGui's mouse (box select, key
// and handle drags) and through script actions: every edit is the core's curve command, undo
// restores the scene bit for bit, edited scenes reload, and playback keeps real time by
// dropping frames under a slow injected clock.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <glm/common.hpp>

#include "cli_helpers.h"
#include "mimic/anim/frame_evaluator.h"
#include "mimic/mask/mask_io.h"
#include "mimic/viewer/curve_editor.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

constexpr int kWidth = 1000, kHeight = 640;
const ChannelTarget kJaw{ChannelKind::Action, "jaw_open"};
const ChannelTarget kProcerus{ChannelKind::Action, "procerus"};

std::filesystem::path tempDir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("viewer_timeline_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

Curve curveOf(std::vector<std::pair<double, double>> frameValues) {
  Curve c;
  for (auto [f, v] : frameValues) EXPECT_TRUE(insertKeyInPlace(c, f / 24.0, v).ok());
  return c;
}

// Jaw keys at frames 1, 12, 24, 36, 48; procerus at 6 and 30.
Scene testScene() {
  Scene s;
  s.frameEnd = 60;
  s.channels.push_back({kJaw, curveOf({{1, 0.0}, {12, 0.7}, {24, 0.2}, {36, 0.9}, {48, 0.0}})});
  s.channels.push_back({kProcerus, curveOf({{6, 0.1}, {30, 0.5}})});
  return s;
}

class Timeline : public SharedViewerSuite<Timeline> {
 protected:
  static void SetUpTestSuite() {
    Expected<ViewerDocument> doc = ViewerDocument::create(testScene(), referenceMask());
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    ViewerOptions options;
    open(std::move(doc), kWidth, kHeight, options, tempDir());
  }
  void SetUp() override {
    SharedViewerSuite::SetUp();
    if (IsSkipped()) return;
    // Every test starts from the test scene with nothing to undo into.
    while (doc().undo()) {
    }
    ASSERT_EQ(doc().scene(), testScene());
    ASSERT_TRUE(run("channels action:jaw_open action:procerus\nselect-none").ok);
  }

  ScriptSummary run(const std::string& text) {
    ScriptSummary s = runScriptText(*host_, text);
    EXPECT_TRUE(s.ok) << s.message;
    return s;
  }
  ScriptSummary runFailing(const std::string& text) { return runScriptText(*host_, text); }
  // Whole pixels, so that the script's words are exactly the positions the test computes with.
  static std::string at(glm::vec2 p) {
    return std::to_string(int(p.x)) + " " + std::to_string(int(p.y));
  }
  static glm::vec2 whole(glm::vec2 p) { return glm::round(p); }

  CurveEditor& editor() { return viewer().curveEditor(); }
  const CurveView& view() { return viewer().curveView(); }
  const Curve& curve(const ChannelTarget& t) { return doc().scene().findChannel(t)->curve; }
  glm::vec2 keyPixel(const ChannelTarget& t, size_t k) {
    const Key& key = curve(t).keys[k];
    return view().toPixel({key.time, key.value});
  }
};

TEST_F(Timeline, ShowingChannelsFramesAllTheirKeys) {
  const PixelRect& plot = view().plot();
  EXPECT_GT(plot.width, 300.0f);
  EXPECT_GT(plot.height, 60.0f);
  for (const ChannelTarget& t : {kJaw, kProcerus})
    for (size_t k = 0; k < curve(t).keys.size(); ++k)
      EXPECT_TRUE(plot.contains(keyPixel(t, k))) << toString(t) << " key " << k;
}

TEST_F(Timeline, AMouseBoxOnEmptySpaceSelectsExactlyTheKeysInside) {
  // A box from left of frame 10 to right of frame 30, over the upper part of the plot: jaw keys
  // 12 (0.7), 24 (0.2) and procerus 30 (0.5) by value? Decide from curve space, independently.
  const PixelRect& plot = view().plot();
  const glm::vec2 a = whole({view().x(9.0 / 24.0), plot.y + 2.0f});
  const glm::vec2 b = whole({view().x(31.0 / 24.0), view().y(0.15)});
  // Held (`drag ... hold`), the box selects nothing yet; it selects on release.
  ASSERT_TRUE(run("drag " + at(a) + " " + at(b) + " left hold\nframes 1").ok);
  EXPECT_TRUE(editor().selection().empty());
  ASSERT_TRUE(run("release").ok);
  const glm::dvec2 ca = view().toCurve(a), cb = view().toCurve(b);
  std::vector<KeyRef> expected;
  for (size_t c = 0; c < 2; ++c) {
    const Curve& cv = curve(c == 0 ? kJaw : kProcerus);
    for (size_t k = 0; k < cv.keys.size(); ++k) {
      const Key& key = cv.keys[k];
      if (key.time >= ca.x && key.time <= cb.x && key.value <= ca.y && key.value >= cb.y)
        expected.push_back({c, k});
    }
  }
  EXPECT_EQ(expected, (std::vector<KeyRef>{{0, 1}, {0, 2}, {1, 1}})) << "jaw 12, 24; procerus 30";
  EXPECT_EQ(editor().selection(), expected);
  // Shift+click on a selected key deselects it (through the script's select-key toggle, the
  // click path's SelectMode), a click on empty space clears.
  ASSERT_TRUE(run("select-key action:jaw_open 24 toggle").ok);
  EXPECT_EQ(editor().selection(), (std::vector<KeyRef>{{0, 1}, {1, 1}}));
  ASSERT_TRUE(run("click " + at(glm::vec2(plot.x + plot.width - 3.0f, plot.y + 3.0f))).ok);
  EXPECT_TRUE(editor().selection().empty());
  // A click on a key selects it alone.
  ASSERT_TRUE(run("click " + at(keyPixel(kJaw, 3))).ok);
  EXPECT_EQ(editor().selection(), (std::vector<KeyRef>{{0, 3}}));
  // The script's box, in frames and values, goes through the same pixels.
  ASSERT_TRUE(run("select-box 9 1.2 31 0.15").ok);
  EXPECT_EQ(editor().selection(), expected);
}

TEST_F(Timeline, AMouseKeyDragIsTheCoreMoveSnappedToAFrame) {
  const Curve before = curve(kJaw);
  const glm::vec2 from = whole(keyPixel(kJaw, 1));
  // About 3.4 frames right and 20 px up.
  const glm::vec2 to = whole(from + glm::vec2(float(3.4 / 24.0 / view().timePerPixel()), -20.0f));
  ASSERT_TRUE(run("drag " + at(from) + " " + at(to)).ok);
  const glm::dvec2 d = view().deltaToCurve(to - from);
  const double dt = std::round((before.keys[1].time + d.x) * 24.0) / 24.0 - before.keys[1].time;
  Curve expected = before;
  ASSERT_TRUE(moveKeys({1}, dt, d.y)->apply(expected).ok());
  EXPECT_EQ(curve(kJaw), expected);
  EXPECT_NEAR(curve(kJaw).keys[1].time * 24.0, 15.0, 1e-9) << "12 + 3.4 snapped";
  EXPECT_EQ(editor().selection(), (std::vector<KeyRef>{{0, 1}}));
  ASSERT_TRUE(run("undo").ok);
  EXPECT_EQ(doc().scene(), testScene()) << "bit for bit";
}

TEST_F(Timeline, AMouseHandleDragIsTheCoreHandleMove) {
  ASSERT_TRUE(run("select-key action:jaw_open 24").ok);
  const Curve before = curve(kJaw);
  const glm::vec2 from = whole(view().toPixel(before.keys[2].right));
  const glm::vec2 to = from + glm::vec2(12.0f, -25.0f);
  ASSERT_TRUE(run("drag " + at(from) + " " + at(to)).ok);
  Curve expected = before;
  ASSERT_TRUE(setHandlePosition(2, HandleSide::Right, view().toCurve(to))->apply(expected).ok());
  EXPECT_EQ(curve(kJaw), expected);
  EXPECT_NE(curve(kJaw), before);
  EXPECT_EQ(curve(kJaw).keys[2].rightType, HandleType::Aligned) << "auto-clamped made aligned";
  ASSERT_TRUE(run("undo").ok);
  EXPECT_EQ(doc().scene(), testScene());
}

TEST_F(Timeline, ScriptEditsAreTheCoreCommandsAndUndoIsExact) {
  Scene expected = testScene();
  Curve& jaw = expected.channels[0].curve;
  Curve& procerus = expected.channels[1].curve;
  // Select jaw 12 and procerus 30, move them 2 frames and +0.05.
  ASSERT_TRUE(
      run("select-key action:jaw_open 12\nselect-key action:procerus 30 add\nmove-selection 2 0.05")
          .ok);
  // Snapped: the earliest selected key (jaw, frame 12) lands exactly on frame 14.
  const double dt = 14.0 / 24.0 - jaw.keys[1].time;
  ASSERT_TRUE(moveKeys({1}, dt, 0.05)->apply(jaw).ok());
  ASSERT_TRUE(moveKeys({1}, dt, 0.05)->apply(procerus).ok());
  EXPECT_EQ(doc().scene(), expected);
  // Numeric entry on the active key (procerus, clicked last).
  ASSERT_TRUE(run("key-frame 40\nkey-value 0.25").ok);
  ASSERT_TRUE(moveKeys({1}, 40.0 / 24.0 - procerus.keys[1].time, 0.0)->apply(procerus).ok());
  ASSERT_TRUE(insertKey(procerus.keys[1].time, 0.25)->apply(procerus).ok());
  EXPECT_EQ(doc().scene(), expected);
  // Handle types and a handle drag by an offset.
  ASSERT_TRUE(run("select-key action:jaw_open 36\nhandle-type free\nhandle-type vector left\n"
                  "drag-handle action:jaw_open 36 right 2 0.3")
                  .ok);
  ASSERT_TRUE(setHandleType({3}, HandleSides::Both, HandleType::Free)->apply(jaw).ok());
  ASSERT_TRUE(setHandleType({3}, HandleSides::Left, HandleType::Vector)->apply(jaw).ok());
  const glm::dvec2 to = jaw.keys[3].right + glm::dvec2(2.0 / 24.0, 0.3);
  ASSERT_TRUE(setHandlePosition(3, HandleSide::Right, to)->apply(jaw).ok());
  EXPECT_EQ(doc().scene(), expected);
  // Interpolation, copy and paste at frame 50 (the earliest copied key lands there).
  ASSERT_TRUE(run("select-key action:jaw_open 24\nselect-key action:jaw_open 36 add\n"
                  "selection-interpolation linear\ncopy-keys\npaste-keys 50")
                  .ok);
  ASSERT_TRUE(setInterpolation({2, 3}, Interpolation::Linear)->apply(jaw).ok());
  Expected<CurveClipboard> clip = copyKeys(jaw, {2, 3});
  ASSERT_TRUE(clip.ok());
  ASSERT_TRUE(pasteKeys(*clip, 50.0 / 24.0 - jaw.keys[2].time)->apply(jaw).ok());
  EXPECT_EQ(doc().scene(), expected);
  EXPECT_EQ(editor().selection(), (std::vector<KeyRef>{{0, 5}, {0, 6}})) << "the pasted keys";
  // Delete through the shortcut path.
  ASSERT_TRUE(run("curve-shortcut delete").ok);
  ASSERT_TRUE(deleteKeys({5, 6})->apply(jaw).ok());
  EXPECT_EQ(doc().scene(), expected);
  // Extrapolation of both shown channels.
  ASSERT_TRUE(run("extrapolation linear").ok);
  ASSERT_TRUE(setExtrapolation(Extrapolation::Linear)->apply(jaw).ok());
  ASSERT_TRUE(setExtrapolation(Extrapolation::Linear)->apply(procerus).ok());
  EXPECT_EQ(doc().scene(), expected);

  // Saved and reloaded: the same curves.
  const std::filesystem::path path = tempDir() / "edited.mimic";
  ASSERT_TRUE(run("save " + path.string()).ok);
  Expected<Scene> loaded = loadScene(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->channels, expected.channels);
  // Each edit was one undo entry (copy is none): ten undos restore the scene bit for bit.
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(doc().undo()) << i;
  EXPECT_EQ(doc().scene(), testScene());
  EXPECT_FALSE(doc().canUndo());
}

TEST_F(Timeline, FramingActionsFitTheKeys) {
  ASSERT_TRUE(run("select-key action:procerus 6\nframe-keys selected\nframes 1").ok);
  EXPECT_TRUE(view().plot().contains(keyPixel(kProcerus, 0)));
  EXPECT_FALSE(view().plot().contains(keyPixel(kJaw, 3))) << "frame 36 is off to the right";
  ASSERT_TRUE(run("curve-shortcut frame-all\nframes 1").ok);
  for (size_t k = 0; k < curve(kJaw).keys.size(); ++k)
    EXPECT_TRUE(view().plot().contains(keyPixel(kJaw, k)));
}

TEST_F(Timeline, PlaybackKeepsRealTimeByDroppingFrames) {
  // Displayed frames of 0.125 s at 24 fps (a slow machine): each advances 3 frames.
  ASSERT_TRUE(run("loop off\nframe 1\nplay 6 0.125").ok);
  EXPECT_EQ(doc().frame(), 19) << "0.75 s of real time is 18 frames";
  const ViewerFrameStats& s = viewer().stats();
  EXPECT_EQ(s.playbackAdvanced, 18);
  EXPECT_EQ(s.playbackShown, 6);
  EXPECT_EQ(s.playbackStep, 3);
  EXPECT_TRUE(s.behind) << "the overlay says frames were dropped";
  // The frame shown is still exactly the scene's frame 19: dropped frames were simulated.
  Expected<FrameEvaluator> evaluator = FrameEvaluator::create(doc().scene(), doc().mask());
  ASSERT_TRUE(evaluator.ok());
  Expected<FrameResult> f19 = evaluator->evaluate(19);
  ASSERT_TRUE(f19.ok());
  EXPECT_EQ(viewer().displayedMesh().positions, f19->positions);
  // At the scene's rate, every frame is shown.
  ASSERT_TRUE(run("frame 1\nplay 5").ok);
  EXPECT_EQ(doc().frame(), 6);
  EXPECT_EQ(viewer().stats().playbackAdvanced, 5);
  EXPECT_EQ(viewer().stats().playbackShown, 5);
  // Without loop, playback stops at the last frame; with it, it wraps.
  ASSERT_TRUE(run("frame 55\nplay 4 0.125").ok);
  EXPECT_EQ(doc().frame(), 60);
  EXPECT_FALSE(viewer().playing());
  ASSERT_TRUE(run("loop on\nframe 55\nplay 1 0.5").ok);
  EXPECT_EQ(doc().frame(), 7) << "55 + 12 wraps over 1-60";
  ASSERT_TRUE(run("frame 1").ok);
}

TEST_F(Timeline, BadLinesNameTheFileAndLine) {
  auto parseError = [](const std::string& text) {
    Expected<Script> s = parseScript(text, "t.script");
    return s.ok() ? std::string("(parsed)") : s.error().message;
  };
  EXPECT_NE(parseError("frames 1\nhandle-type wobbly").find("t.script:2: handle-type: 'wobbly'"),
            std::string::npos)
      << parseError("frames 1\nhandle-type wobbly");
  EXPECT_NE(parseError("select-box 1 2 3").find("t.script:1: 'select-box' takes 4 to 5"),
            std::string::npos);
  EXPECT_NE(parseError("select-key action:jaw_open 3 maybe").find("must be one of add, toggle"),
            std::string::npos);
  EXPECT_NE(parseError("drag-handle action:jaw_open 3 up 1 1").find("must be one of left, right"),
            std::string::npos);
  EXPECT_NE(parseError("curve-shortcut explode").find("t.script:1: curve-shortcut: unknown"),
            std::string::npos);
  EXPECT_NE(parseError("paste-keys soon").find("is not a number"), std::string::npos);
  EXPECT_NE(parseError("play 3 -1").find("SECONDS must be >= 0"), std::string::npos);
  // Runtime: the action names what is missing, and nothing changes.
  ScriptSummary s = runFailing("frames 1\nselect-key action:jaw_open 7");
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.badInput);
  EXPECT_NE(s.message.find("test.script:2: select-key: action:jaw_open has no key at frame 7"),
            std::string::npos)
      << s.message;
  s = runFailing("select-none\nmove-selection 1 0");
  EXPECT_NE(s.message.find("test.script:2: move-selection: move keys: no keys selected"),
            std::string::npos)
      << s.message;
  s = runFailing("channels action:jaw_open\ndrag-handle action:procerus 6 left 1 0");
  EXPECT_NE(s.message.find("test.script:2: drag-handle: action:procerus is not shown"),
            std::string::npos)
      << s.message;
  EXPECT_EQ(doc().scene(), testScene());
}

}  // namespace
}  // namespace mimic
