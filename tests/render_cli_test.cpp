// Tests of `mimic render` as a user (or a render farm) runs it: a short scene made here, coarse
// tessellation, 160x120 images. Checked: bad input exits 2 before any frame is rendered (and
// creates nothing), a failing frame exits 1 while the other frames still render, partial
// ranges give the same bytes as a full run (PNG and EXR), the progress formats, and the
// options a farm relies on (--skip-existing, --dry-run, the default range and pattern).
//
// These tests need EGL (Mesa's llvmpipe is enough); where it is missing they fail.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "mimic/render/png_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_cli::CliRun;
using testing_cli::runMimic;
using testing_cli::runMimicSplit;
using Json = nlohmann::json;

// Eight frames at 24 fps: the inner brows rise and the face ages from 40 to 70 in the first
// third of a second, then hold.
constexpr const char* kScene = R"({
  "format": "mimic-scene", "version": 1, "fps": 24.0, "frames": [1, 8],
  "channels": [
    {"target": "action:frontalis_inner_l", "keys": [{"t": 0.0, "v": 0.0}, {"t": 0.3, "v": 1.0}]},
    {"target": "action:frontalis_inner_r", "keys": [{"t": 0.0, "v": 0.0}, {"t": 0.3, "v": 1.0}]},
    {"target": "age", "keys": [{"t": 0.0, "v": 40.0}, {"t": 0.3, "v": 70.0}]}
  ]
})";

// Small and coarse, so that a test takes seconds even in a sanitizer build.
constexpr const char* kFast = " --density 2 --refinement 1";

class RenderCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_render_cli_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scene_ = write("shot.mimic", kScene);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // `mimic render SCENE ARGS` with the fast options (and 160x120 unless ARGS give a size).
  CliRun render(const std::string& args, const std::string& scene = "") const {
    const std::string size = args.find("--size") == std::string::npos ? " --size 160x120" : "";
    return runMimicSplit("render " + (scene.empty() ? scene_ : scene) + kFast + size + " " + args);
  }
  std::string out(const std::string& pattern) const { return (dir_ / pattern).string(); }
  static std::string bytes(const fs::path& p) {
    Expected<std::string> b = readFile(p);
    EXPECT_TRUE(b.ok()) << p;
    return b ? *b : std::string();
  }
  static std::vector<Json> jsonLines(const std::string& text) {
    std::vector<Json> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      Json j = Json::parse(line, nullptr, false);
      EXPECT_FALSE(j.is_discarded()) << "not JSON: " << line;
      lines.push_back(std::move(j));
    }
    return lines;
  }

  fs::path dir_;
  std::string scene_;
};

// ------------------------------------------------------------ bad input: exit 2, nothing made

TEST_F(RenderCliTest, BadSceneExitsTwoWithJsonPathsBeforeAnyFrame) {
  const std::string bad = write("bad.mimic", R"({
    "format": "mimic-scene", "version": 1, "fps": 0.0,
    "channels": [{"target": "age", "keys": [{"t": "x", "v": 1.0}]}],
    "camera": {"fovy": 20}
  })");
  const CliRun r = render("--out " + out("o/f_####.png"), bad);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("mimic render: " + bad + ": /fps: must be in"));
  EXPECT_THAT(r.err, HasSubstr("/channels/0/keys/0/t: must be a number"));
  EXPECT_THAT(r.err, HasSubstr("/camera/fovy: is not a known member"));
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(RenderCliTest, UnknownTargetAndMissingSceneExitTwo) {
  const std::string bad = write("target.mimic", R"({"format": "mimic-scene", "version": 1,
    "channels": [{"target": "action:smile", "keys": [{"t": 0.0, "v": 1.0}]}]})");
  CliRun r = render("--out " + out("o/f_####.png"), bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("/channels/0/target"));
  EXPECT_THAT(r.err, HasSubstr("smile"));
  r = render("", (dir_ / "no_such.mimic").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no_such.mimic"));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(RenderCliTest, BadArgumentsExitTwoAndNameTheOption) {
  const std::string o = " --out " + out("o/f_####.png");
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"--frames 5-2" + o, "--frames: frame spec \"5-2\""},
           {"--frames 0-3" + o, "frame 0 is before the scene's first frame 1"},
           {"--frames 1,,2" + o, "--frames"},
           {"--size 0x10" + o, "--size: expected WIDTHxHEIGHT"},
           {"--size big" + o, "--size"},
           {"--progress fancy" + o, "--progress: expected auto, tty, lines or json"},
           {"--out " + out("o/f_####.jpg"), "unknown image format '.jpg'"},
           {"--frames 1-3 --out " + out("o/still.png"), "has no '#' for the frame number"},
           {"--out " + out("o/"), "names a directory"},
       }) {
    const CliRun r = render(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_THAT(r.err, HasSubstr("mimic render: ")) << c.args;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// ------------------------------------------------------------ rendering

TEST_F(RenderCliTest, RendersPngFramesThatShowTheFace) {
  const CliRun r = render("--frames 1,8 --progress lines --out " + out("png/f_###.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("frame 1 [1/2] " + out("png/f_001.png")));
  EXPECT_THAT(r.out, HasSubstr("frame 8 [2/2] " + out("png/f_008.png")));
  EXPECT_THAT(r.out, HasSubstr(" ms (simulation "));
  EXPECT_THAT(r.out, HasSubstr("rendered 2 of 2 frames"));
  Expected<RgbaImage> first = readPng(dir_ / "png/f_001.png");
  Expected<RgbaImage> last = readPng(dir_ / "png/f_008.png");
  ASSERT_TRUE(first.ok() && last.ok());
  EXPECT_EQ(first->width, 160);
  EXPECT_EQ(first->height, 120);
  // The face fills the middle: its pixels are warmer (red > blue) than the grey background.
  const size_t centre = 4 * (60 * 160 + 80);
  EXPECT_GT(int(first->rgba[centre]), int(first->rgba[centre + 2]) + 10);
  EXPECT_EQ(first->rgba[0], first->rgba[1]);  // the corner is the neutral grey background
  // Raised brows and age 70 change the picture.
  EXPECT_NE(first->rgba, last->rgba);
  EXPECT_FALSE(fs::exists(dir_ / "png/f_002.png"));
}

TEST_F(RenderCliTest, PartialRangesGiveTheSameBytes) {
  // A farm task that renders 6-8 alone must produce what a run of 3-8 produces.
  CliRun r = render("--frames 3-8 --out " + out("full/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = render("--frames 6-8 --out " + out("part/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  for (int f = 6; f <= 8; ++f) {
    const std::string name = "f_000" + std::to_string(f) + ".png";
    const std::string a = bytes(dir_ / "full" / name), b = bytes(dir_ / "part" / name);
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << name << " differs between the full and the partial run";
  }
  // Frames out of order (a checkpoint rewind inside one run) give the same bytes too.
  r = render("--frames 8,6 --out " + out("rev/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(bytes(dir_ / "rev/f_0006.png") == bytes(dir_ / "full/f_0006.png"));
  EXPECT_TRUE(bytes(dir_ / "rev/f_0008.png") == bytes(dir_ / "full/f_0008.png"));
  // Frames at different times differ (the test could not pass with a constant image).
  EXPECT_FALSE(bytes(dir_ / "full/f_0003.png") == bytes(dir_ / "full/f_0008.png"));
}

TEST_F(RenderCliTest, ExrFramesHaveTheChannelsAndPartialRangesMatch) {
  CliRun r = render("--frames 4-6 --out " + out("exr/f_####.exr"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = render("--frames 6 --out " + out("exr1/f_####.exr"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(bytes(dir_ / "exr/f_0006.exr") == bytes(dir_ / "exr1/f_0006.exr"));
  EXPECT_FALSE(bytes(dir_ / "exr/f_0004.exr") == bytes(dir_ / "exr/f_0006.exr"));
  if (testing_cli::runShell("command -v exrheader >/dev/null 2>&1").code != 0)
    GTEST_SKIP() << "exrheader is not installed (apt-get install openexr)";
  const CliRun h = testing_cli::runShell("exrheader " + out("exr/f_0006.exr") + " 2>&1");
  ASSERT_EQ(h.code, 0) << h.out;
  for (const char* c : {"R, 16-bit", "G, 16-bit", "B, 16-bit", "A, 16-bit", "Z, 32-bit",
                        "N.X, 32-bit", "N.Y, 32-bit", "N.Z, 32-bit", "worldToNDC",
                        "framesPerSecond (type rational): 24/1", "Mimic frame 6"})
    EXPECT_THAT(h.out, HasSubstr(c));
}

TEST_F(RenderCliTest, AFailedFrameExitsOneAndTheOthersStillRender) {
  // A directory where frame 2's file should go: that frame cannot be written.
  fs::create_directories(dir_ / "o/f_0002.png");
  const CliRun r = render("--frames 1-3 --progress json --out " + out("o/f_####.png"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("mimic render: frame 2: "));
  EXPECT_THAT(r.err, HasSubstr("f_0002.png"));
  EXPECT_THAT(r.err, HasSubstr("1 of 3 frames failed: 2"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o/f_0001.png"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o/f_0003.png"));
  const std::vector<Json> lines = jsonLines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[1]["status"], "failed");
  EXPECT_THAT(lines[1]["error"].get<std::string>(), HasSubstr("f_0002.png"));
  EXPECT_EQ(lines[3]["event"], "done");
  EXPECT_EQ(lines[3]["failed"], Json::array({2}));
  EXPECT_EQ(lines[3]["rendered"], 2);
}

// ------------------------------------------------------------ progress and farm options

TEST_F(RenderCliTest, JsonProgressHasOneObjectPerFrame) {
  const CliRun r = render("--frames 2-3 --progress json --out " + out("j/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Json> lines = jsonLines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  for (int i = 0; i < 2; ++i) {
    const Json& j = lines[size_t(i)];
    EXPECT_EQ(j["event"], "frame");
    EXPECT_EQ(j["frame"], 2 + i);
    EXPECT_EQ(j["index"], i);
    EXPECT_EQ(j["total"], 2);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["file"], out("j/f_000" + std::to_string(2 + i) + ".png"));
    for (const char* k : {"seconds", "simulation", "bulge", "normals", "draw", "write"}) {
      ASSERT_TRUE(j[k].is_number()) << k;
      EXPECT_GE(j[k].get<double>(), 0.0) << k;
    }
    EXPECT_GT(j["draw"].get<double>(), 0.0);
    EXPECT_LE(j["draw"].get<double>() + j["simulation"].get<double>(),
              j["seconds"].get<double>() + 1e-6);
  }
  // Frame 2 needs frame 1 simulated first: a warm-up frame, not rendered.
  EXPECT_EQ(lines[0]["warmup_frames"], 1);
  EXPECT_EQ(lines[1]["warmup_frames"], 0);
  EXPECT_EQ(lines[2]["event"], "done");
  EXPECT_EQ(lines[2]["rendered"], 2);
  EXPECT_EQ(lines[2]["failed"], Json::array());
}

TEST_F(RenderCliTest, TtyProgressRewritesOneLine) {
  const CliRun r = render("--frames 1-2 --progress tty --out " + out("t/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\r\x1b[Kframe 1  1/2  50%"));
  EXPECT_THAT(r.out, HasSubstr("\r\x1b[Kframe 2  2/2  100%"));
  EXPECT_THAT(r.out, HasSubstr(" fps  ETA 0:00"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;  // progress + summary
}

TEST_F(RenderCliTest, SkipExistingRendersOnlyWhatIsMissing) {
  ASSERT_EQ(render("--frames 1 --out " + out("s/f_####.png")).code, 0);
  const std::string before = bytes(dir_ / "s/f_0001.png");
  std::ofstream(dir_ / "s/f_0001.png", std::ios::app) << "x";  // would be replaced if redone
  const CliRun r =
      render("--frames 1-2 --skip-existing --progress json --out " + out("s/f_####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Json> lines = jsonLines(r.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["status"], "skipped");
  EXPECT_EQ(lines[1]["status"], "ok");
  EXPECT_EQ(lines[2]["skipped"], 1);
  EXPECT_EQ(bytes(dir_ / "s/f_0001.png"), before + "x");
  EXPECT_TRUE(fs::exists(dir_ / "s/f_0002.png"));
}

TEST_F(RenderCliTest, DryRunListsTheSceneRangeAndDefaultPattern) {
  // No --frames: the scene's range; no --out: out/<scene name>_####.png.
  const CliRun r = runMimicSplit("render " + scene_ + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string expected;
  for (int f = 1; f <= 8; ++f)
    expected += std::to_string(f) + " out/shot_000" + std::to_string(f) + ".png\n";
  EXPECT_EQ(r.out, expected);
  EXPECT_FALSE(fs::exists("out/shot_0001.png"));
  const CliRun j = render("--frames 1-8x3 --dry-run --progress json --out " + out("d/####.exr"));
  ASSERT_EQ(j.code, 0) << j.err;
  const std::vector<Json> lines = jsonLines(j.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[2]["frame"], 7);
  EXPECT_EQ(lines[2]["file"], out("d/0007.exr"));
  EXPECT_FALSE(fs::exists(dir_ / "d"));
}

}  // namespace
}  // namespace mimic
