// The viewer offscreen (EGL surfaceless, ImGui into a framebuffer object), driven by scripts as
// `mimic view SCENE --script FILE` drives it: pictures, poses, undo, saving, and errors.
#include "mimic/viewer/viewer_script.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "cli_helpers.h"
#include "mimic/anim/frame_evaluator.h"
#include "mimic/mask/mask_io.h"
#include "mimic/viewer/viewer_host.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

using testing_cli::runMimic;

constexpr int kWidth = 800, kHeight = 560;
// Dear ImGui's default font: a title bar or a text line is about 17 px tall.
constexpr float kLineHeight = 17.0f;

std::filesystem::path tempDir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("viewer_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// One viewer for the whole file: building the rig and compiling shaders is the slow part.
class ViewerScript : public SharedViewerSuite<ViewerScript> {
 protected:
  static void SetUpTestSuite() {
    Expected<ViewerDocument> doc = ViewerDocument::create(Scene{}, referenceMask());
    ASSERT_TRUE(doc.ok());
    ViewerOptions options;
    open(std::move(doc), kWidth, kHeight, options, tempDir());
  }

  // Runs script text on the shared viewer; fails the test with the script's message.
  ScriptSummary run(const std::string& text) { return runScriptText(*host_, text); }
  std::vector<glm::vec3> positions() { return viewer().displayedMesh().positions; }
};

double maxDistance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, double(glm::length(a[i] - b[i])));
  return d;
}

TEST_F(ViewerScript, ScreenshotShowsTheFaceAndThePanels) {
  const std::filesystem::path png = tempDir() / "face.png";
  const ScriptSummary s = run("screenshot " + png.string());
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(s.screenshots, 1);
  Expected<RgbaImage> image = readPng(png);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->width, kWidth);
  ASSERT_EQ(image->height, kHeight);
  const ViewerLayout& l = viewer().layout();
  // The viewport's centre is skin (warm: red above blue), its corner the grey background.
  auto pixel = [&](int x, int y) { return &image->rgba[(size_t(y) * kWidth + x) * 4]; };
  const uint8_t* centre =
      pixel(l.viewportX + l.viewportWidth / 2, l.viewportY + l.viewportHeight / 2);
  EXPECT_GT(int(centre[0]), int(centre[2]) + 15) << "skin at the centre";
  const uint8_t* corner =
      pixel(l.viewportX + l.viewportWidth - 3, l.viewportY + l.viewportHeight - 3);
  EXPECT_LE(std::abs(int(corner[0]) - int(corner[2])), 6) << "grey background in the corner";
  // Panels: the left panel is ImGui's dark window background, unlike the viewport.
  const uint8_t* panel = pixel(10, l.viewportY + l.viewportHeight - 10);
  EXPECT_LT(int(panel[0]) + panel[1] + panel[2], 3 * 60);
  // Not a flat image: many distinct colours.
  std::vector<uint32_t> colours;
  for (size_t i = 0; i < image->rgba.size(); i += 4 * 97)
    colours.push_back(uint32_t(image->rgba[i]) << 16 | uint32_t(image->rgba[i + 1]) << 8 |
                      image->rgba[i + 2]);
  std::sort(colours.begin(), colours.end());
  EXPECT_GT(std::unique(colours.begin(), colours.end()) - colours.begin(), 200);
}

TEST_F(ViewerScript, SliderMovesTheFaceAndUndoBringsItBack) {
  ASSERT_TRUE(run("settle").ok);
  const std::vector<glm::vec3> rest = positions();
  const std::vector<double> restAmplitudes = viewer().document().pose().amplitudes;
  ScriptSummary s = run("slider zygomatic_major_l 1 linked\nsettle\nframes 1");
  ASSERT_TRUE(s.ok) << s.message;
  const std::vector<glm::vec3> smiling = positions();
  const double moved = maxDistance(rest, smiling);
  EXPECT_GT(moved, 2.0) << "a full smile moves the mouth corners by millimetres";
  s = run("undo\nsettle\nframes 1");
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(viewer().document().pose().amplitudes, restAmplitudes) << "undo restores the pose";
  // The skin relaxes back (settle stops below 0.05 mm/s, so slow modes keep a little offset).
  EXPECT_LT(maxDistance(rest, positions()), 0.1 * moved) << "and the skin returns to rest";
  s = run("redo\nsettle\nframes 1");
  ASSERT_TRUE(s.ok);
  EXPECT_LT(maxDistance(smiling, positions()), 0.1 * moved);
  ASSERT_TRUE(run("undo\nsettle").ok);
}

TEST_F(ViewerScript, TheSkinKeepsRealTimeInFrames) {
  ASSERT_TRUE(run("preset surprise").ok);
  const std::vector<glm::vec3> before = positions();
  ASSERT_TRUE(run("frames 2").ok);
  const ViewerFrameStats& s = viewer().stats();
  EXPECT_DOUBLE_EQ(s.simulated, 1.0 / 60.0);
  EXPECT_GT(s.substeps, 0);
  EXPECT_GT(s.simulationMs, 0.0);
  EXPECT_GT(maxDistance(before, positions()), 0.0) << "the skin starts moving toward the pose";
  ASSERT_TRUE(run("undo\nsettle").ok);
}

TEST_F(ViewerScript, AgeDeepensTheWrinkles) {
  ASSERT_TRUE(run("preset surprise\nsettle\nage 30\nframes 1").ok);
  const std::vector<glm::vec3> young = positions();
  ASSERT_TRUE(run("age 80\nframes 1").ok);
  EXPECT_GT(maxDistance(young, positions()), 0.3) << "bulges at 80";
  ASSERT_TRUE(run("undo\nundo\nsettle").ok) << "age 30 was no change, so two edits";
}

TEST_F(ViewerScript, OverlaysChangeThePicture) {
  const std::filesystem::path a = tempDir() / "plain.png", b = tempDir() / "lines.png";
  ASSERT_TRUE(run("overlay wrinkles off\noverlay points off\noverlay timings off\nscreenshot " +
                  a.string() + "\noverlay wrinkles on\nselect forehead_1\nscreenshot " + b.string())
                  .ok);
  Expected<RgbaImage> plain = readPng(a), lines = readPng(b);
  ASSERT_TRUE(plain.ok() && lines.ok());
  const ViewerLayout& l = viewer().layout();
  EXPECT_GT(meanDifference(*plain, *lines, l.viewportX, l.viewportY, l.viewportX + l.viewportWidth,
                           l.viewportY + l.viewportHeight),
            0.5);
  EXPECT_EQ(viewer().selectedWrinkle(), 0);
  ASSERT_TRUE(run("select none\noverlay timings on").ok);
}

TEST_F(ViewerScript, KeysSaveAndReloadIdentically) {
  const std::filesystem::path scene = tempDir() / "keyed.mimic";
  const ScriptSummary s =
      run("frame 1\nslider jaw_open 0.6\nkey\nframe 30\nslider jaw_open 0\nkey\n"
          "interpolation action:jaw_open 0 linear\nmove-key action:jaw_open 1 -6.4 0.1\nsave " +
          scene.string());
  ASSERT_TRUE(s.ok) << s.message;
  Expected<Scene> loaded = loadScene(scene);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(*loaded, viewer().document().scene());
  const Channel* c = loaded->findChannel({ChannelKind::Action, "jaw_open"});
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(c->curve.keys.size(), 2u);
  EXPECT_DOUBLE_EQ(c->curve.keys[1].time * loaded->fps, 24.0) << "snapped to frame 30 - 6";
  EXPECT_DOUBLE_EQ(c->curve.keys[1].value, 0.1);
  EXPECT_FALSE(viewer().document().isDirty());
  // The playhead follows the curve: halfway between the keys (linear).
  ASSERT_TRUE(run("frame 12").ok);
  const double a = viewer().document().pose().amplitudes[26];
  EXPECT_EQ(viewer().document().mask().actions[26].id, "jaw_open");
  EXPECT_NEAR(a, evaluateCurve(c->curve, 12.0 / loaded->fps), 1e-12);
  ASSERT_TRUE(run("undo\nundo\nundo\nundo\nundo\nundo").ok);
  EXPECT_TRUE(viewer().document().scene().channels.empty());
  EXPECT_TRUE(viewer().document().isDirty()) << "the file has the keys, the document not";
}

TEST_F(ViewerScript, PlaybackShowsTheScenesFramesExactly) {
  ScriptSummary s =
      run("frame 1\nslider jaw_open 0.8\nkey\nframe 10\nslider jaw_open 0\nkey\nframe 1\nplay 4");
  ASSERT_TRUE(s.ok) << s.message;
  ViewerDocument& doc = viewer().document();
  EXPECT_EQ(doc.frame(), 5);
  EXPECT_TRUE(viewer().showingTimeline());
  // The same bytes as the frame evaluator (what `mimic render` draws) gives for frame 5.
  Expected<FrameEvaluator> evaluator = FrameEvaluator::create(doc.scene(), doc.mask());
  ASSERT_TRUE(evaluator.ok()) << evaluator.error().message;
  Expected<FrameResult> frame5 = evaluator->evaluate(5);
  ASSERT_TRUE(frame5.ok());
  EXPECT_EQ(viewer().displayedMesh().positions, frame5->positions);
  const double posed = maxDistance(evaluator->restMesh().mesh.positions, frame5->positions);
  EXPECT_GT(posed, 2.0) << "the jaw is open at frame 5";
  // A slider goes live from where the face is: one 1/60 s frame later it has moved a little
  // (the jaw was closing), not jumped back to rest.
  s = run("slider procerus 0.2\nframes 1");
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_FALSE(viewer().showingTimeline());
  const double jump = maxDistance(frame5->positions, positions());
  EXPECT_GT(jump, 0.0);
  EXPECT_LT(jump, 0.25 * posed);
  while (doc.undo()) {
  }
  doc.setFrame(doc.scene().frameStart);
  ASSERT_TRUE(run("settle").ok);
}

TEST_F(ViewerScript, ABadSceneFromTheUiGoesToTheStatusLine) {
  const std::filesystem::path bad = tempDir() / "bad.mimic";
  std::ofstream(bad) << "{\"format\": \"mimic-scene\", \"version\": 1, \"fps\": \"fast\"}";
  const Scene before = viewer().document().scene();
  const ScriptSummary s = run("open " + bad.string() + "\nframes 1");
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_TRUE(viewer().statusIsError());
  EXPECT_NE(viewer().status().find(bad.string()), std::string::npos) << viewer().status();
  EXPECT_EQ(viewer().document().scene(), before) << "the open scene stays";
}

TEST_F(ViewerScript, RuntimeErrorsNameTheLine) {
  ScriptSummary s = run("frames 1\nslider no_such_muscle 0.5");
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.badInput);
  EXPECT_NE(s.message.find("test.script:2: slider: unknown facial action 'no_such_muscle'"),
            std::string::npos)
      << s.message;
  s = run("screenshot /nonexistent-dir/x.png");
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.badInput) << "an I/O failure, not the script's content";
  EXPECT_NE(s.message.find("/nonexistent-dir/x.png"), std::string::npos) << s.message;
}

TEST_F(ViewerScript, ClickingAPresetButtonPoses) {
  // A real click through ImGui on the first preset button, at the top of the Actions panel
  // (below the panel's title bar and the "Presets" line).
  ASSERT_TRUE(run("preset neutral").ok);
  const ViewerLayout& l = viewer().layout();
  const float y = l.menuHeight + 2.0f * kLineHeight + 14.0f;
  const std::vector<double> before = viewer().document().pose().amplitudes;
  ASSERT_TRUE(run("click 30 " + std::to_string(y)).ok);
  EXPECT_NE(viewer().document().pose().amplitudes, before)
      << "the click landed on a preset button: " << viewer().document().undoLabel();
  EXPECT_EQ(viewer().document().undoLabel().substr(0, 7), "preset ");
  ASSERT_TRUE(run("preset neutral\nsettle").ok);
}

TEST(ViewerScriptParse, BadLinesAreNamed) {
  auto error = [](const std::string& text) {
    Expected<Script> s = parseScript(text, "s.txt");
    return s.ok() ? std::string("(parsed)") : s.error().message;
  };
  EXPECT_EQ(error("frames 1\n\n# fine\nslidr jaw_open 1").substr(0, 30),
            "s.txt:4: unknown action 'slidr");
  EXPECT_NE(error("slider jaw_open").find("s.txt:1: 'slider' takes 2 to 3 argument(s), got 1"),
            std::string::npos)
      << error("slider jaw_open");
  EXPECT_NE(error("age old").find("s.txt:1: age: YEARS 'old' is not a number"), std::string::npos);
  EXPECT_NE(error("frame 1.5").find("is not an integer"), std::string::npos);
  EXPECT_NE(error("key action jaw").find("is not a channel"), std::string::npos);
  EXPECT_NE(error("overlay wrinkles maybe").find("must be on or off"), std::string::npos);
  EXPECT_NE(error("screenshot \"unterminated").find("s.txt:1: unterminated quote"),
            std::string::npos);
  EXPECT_NE(error("slider jaw_open 1 both").find("linked"), std::string::npos);
  Expected<Script> ok =
      parseScript("slider jaw_open 0.5 linked # a comment\nscreenshot \"a b.png\"\n", "ok");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  ASSERT_EQ(ok->lines.size(), 2u);
  EXPECT_EQ(ok->lines[1].line, 2);
  EXPECT_EQ(ok->lines[1].words[1], "a b.png");
}

TEST(ViewerCli, ScriptRunsOffscreenAndBadScriptsExitTwo) {
  const std::filesystem::path dir = tempDir();
  const std::filesystem::path script = dir / "cli.script", png = dir / "cli.png";
  std::ofstream(script) << "preset happiness_1\nframes 2\nscreenshot " << png.string() << "\n";
  testing_cli::CliRun r =
      runMimic("view --script " + script.string() + " --size 640x400 --samples 1");
  if (r.code == 1 && r.out.find("EGL") != std::string::npos) GTEST_SKIP() << r.out;
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + png.string()), std::string::npos) << r.out;
  Expected<RgbaImage> image = readPng(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->width, 640);

  std::ofstream(script) << "frames 1\nzoom\n";
  r = runMimic("view --script " + script.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("mimic view: " + script.string() + ":2: 'zoom' takes 1 argument(s)"),
            std::string::npos)
      << r.out;
  r = runMimic("view /nonexistent/scene.mimic --script " + script.string());
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST(ViewerCli, NoDisplayIsAClearErrorNotACrash) {
  const testing_cli::CliRun r = testing_cli::runShell("env -u DISPLAY -u WAYLAND_DISPLAY " +
                                                      std::string(MIMIC_BINARY) + " view 2>&1");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("mimic view: cannot open a window"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--script"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mimic
