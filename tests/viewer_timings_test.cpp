// The script's `log-timings`: one line per drawn frame with the frame-time overlay's numbers
// (ViewerFrameStats) and the host's wall time of the frame, which covers the CPU parts.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "mimic/mask/mask_io.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

TEST(ViewerTimings, LogTimingsWritesTheOverlaysNumbersForEachFrame) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("viewer_timings_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::string why;
  std::unique_ptr<OffscreenViewer> host(openSharedViewer(
      ViewerDocument::create(Scene{}, referenceMask()), 640, 480, ViewerOptions{}, dir, &why));
  if (!host) GTEST_SKIP() << "no EGL: " << why;
  Expected<Script> script =
      parseScript("preset surprise\nframes 1\nlog-timings on\nframes 3\nlog-timings off\nframes 2",
                  "timings.script");
  ASSERT_TRUE(script.ok()) << script.error().message;
  std::vector<std::string> lines;
  ScriptOptions options;
  options.log = [&](const std::string& l) {
    if (l.rfind("timings:", 0) == 0) lines.push_back(l);
  };
  const ScriptSummary s = runScript(*script, *host, options);
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_EQ(lines.size(), 3u) << "one line per frame while on";
  for (const std::string& l : lines) {
    double sim = -1, bulge = -1, normals = -1, draw = -1, ui = -1, frame = -1;
    int substeps = -1;
    ASSERT_EQ(std::sscanf(l.c_str(),
                          "timings: simulation %lf substeps %d bulge %lf normals %lf draw %lf "
                          "ui %lf frame %lf",
                          &sim, &substeps, &bulge, &normals, &draw, &ui, &frame),
              7)
        << l;
    EXPECT_GT(substeps, 0) << "1/60 s of skin is simulated in substeps";
    EXPECT_GT(sim, 0.0);
    EXPECT_GT(normals, 0.0);
    EXPECT_GE(draw, 0.0);
    EXPECT_GT(ui, 0.0);
    // The frame's wall time holds the simulation, bulges, normals and panels (%.3f rounding).
    EXPECT_GE(frame + 0.004, sim + bulge + normals + ui) << l;
  }
  host.reset();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mimic
