#pragma once
// A viewer shared by one test suite, made once offscreen (EGL surfaceless) with one sample per
// pixel (llvmpipe: cheap frames) and its configuration and state folders inside the suite's
// temporary folder, so no test reads or writes the user's recent files or autosaves.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "mimic/render/png_io.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"

namespace mimic {

// The viewer, released to the suite (which deletes it in TearDownTestSuite), or null with
// *why saying why it could not be made (no EGL here: the suite's tests then skip).
inline OffscreenViewer* openSharedViewer(Expected<ViewerDocument> doc, int width, int height,
                                         ViewerOptions options, const std::filesystem::path& dir,
                                         std::string* why) {
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  if (!doc) return nullptr;
  options.samples = 1;
  if (options.configDirectory.empty()) options.configDirectory = dir / "config";
  if (options.stateDirectory.empty()) options.stateDirectory = dir / "state";
  Expected<std::unique_ptr<OffscreenViewer>> host =
      OffscreenViewer::create(std::move(*doc), width, height, options);
  if (!host) {
    *why = host.error().message;
    return nullptr;
  }
  return std::move(*host).release();
}

// A test suite sharing one offscreen viewer (building the rig and compiling the shaders is the
// slow part). The suite's SetUpTestSuite() makes it with open(); the viewer and the suite's
// folder are removed after the last test, and every test skips where no viewer could be made
// (no EGL). A suite that overrides SetUp() calls this one first and returns if IsSkipped().
template <class Suite>
class SharedViewerSuite : public ::testing::Test {
 protected:
  static void open(Expected<ViewerDocument> doc, int width, int height, ViewerOptions options,
                   const std::filesystem::path& dir) {
    dir_ = dir;
    host_ = openSharedViewer(std::move(doc), width, height, std::move(options), dir, &skipReason_);
  }
  static void TearDownTestSuite() {
    delete host_;
    host_ = nullptr;
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  void SetUp() override {
    if (!host_) GTEST_SKIP() << "no EGL: " << skipReason_;
  }
  Viewer& viewer() { return host_->viewer(); }
  ViewerDocument& doc() { return viewer().document(); }

  static inline OffscreenViewer* host_ = nullptr;
  static inline std::string skipReason_;
  static inline std::filesystem::path dir_;
};

// Mean absolute difference of two RGBA images over the rectangle [x0, x1) x [y0, y1), per
// colour channel (alpha ignored).
inline double meanDifference(const RgbaImage& a, const RgbaImage& b, int x0, int y0, int x1,
                             int y1) {
  double sum = 0.0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const size_t i = (size_t(y) * size_t(a.width) + size_t(x)) * 4 + size_t(c);
        sum += std::abs(int(a.rgba[i]) - int(b.rgba[i]));
      }
  return sum / (3.0 * (x1 - x0) * (y1 - y0));
}

// Runs script text (named test.script in messages) on the viewer; a script that does not parse
// fails the test and comes back as a failed summary.
inline ScriptSummary runScriptText(OffscreenViewer& host, const std::string& text) {
  Expected<Script> script = parseScript(text, "test.script");
  EXPECT_TRUE(script.ok()) << (script.ok() ? "" : script.error().message);
  if (!script) return {false, true, script.error().message};
  return runScript(*script, host);
}

}  // namespace mimic
