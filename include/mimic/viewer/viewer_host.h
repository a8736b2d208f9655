#pragma once
// The viewer's two hosts: a window (GLFW, OpenGL 3.3 core, the ImGui GLFW backend) for people,
// and an offscreen one (EGL surfaceless, an RGBA8 framebuffer object, ImGui fed by hand) for
// scripts, tests and documentation screenshots. Both run the same Viewer, so a screenshot of
// the offscreen host shows exactly the panels and viewport a window shows.
//
// Contract: runViewerWindow() returns when the user quits (after the unsaved-changes prompt);
// an Error when no window can be opened (GLFW fails without a display: the message says so and
// suggests --script), or the GL context is too old. OffscreenViewer::create() needs EGL
// (Mesa's llvmpipe will do); its frames advance the skin by the elapsed time given, so a script
// gives the same pictures on every run.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mimic/render/egl_context.h"
#include "mimic/render/png_io.h"
#include "mimic/util/expected.h"
#include "mimic/viewer/viewer.h"

namespace mimic {

struct WindowOptions {
  int width = 1600, height = 960;
  ViewerOptions viewer;
  bool vsync = true;
};

Status runViewerWindow(ViewerDocument document, const WindowOptions& options = {});

// Mouse state for one offscreen frame (window pixels, origin top left).
struct OffscreenMouse {
  float x = -1.0f, y = -1.0f;  // negative: outside the window
  bool down[3] = {false, false, false};
  float wheel = 0.0f;
  bool shift = false;
};

// Keyboard state for one offscreen frame, fed to ImGui as its GLFW backend feeds it
// (viewer_keys.h): the GLFW key codes held down (every other key is up; a key goes down in the
// first frame that lists it) and the characters typed (UTF-8).
struct OffscreenKeyboard {
  std::vector<int> held;
  std::string text;
};

class OffscreenViewer {
 public:
  static Expected<std::unique_ptr<OffscreenViewer>> create(ViewerDocument document, int width,
                                                           int height,
                                                           const ViewerOptions& options = {});
  ~OffscreenViewer();
  OffscreenViewer(const OffscreenViewer&) = delete;
  OffscreenViewer& operator=(const OffscreenViewer&) = delete;

  // One viewer frame: `elapsed` seconds of real time pass (the skin's clock).
  Status frame(double elapsed, const OffscreenMouse& mouse = {});
  Status frame(double elapsed, const OffscreenMouse& mouse, const OffscreenKeyboard& keys);
  // The last frame's pixels, top row first.
  Expected<RgbaImage> readPixels() const;

  Viewer& viewer() { return *viewer_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  OffscreenViewer() = default;
  std::unique_ptr<EglContext> context_;  // destroyed last
  unsigned int framebuffer_ = 0, colour_ = 0, depth_ = 0;
  std::unique_ptr<Viewer> viewer_;
  int width_ = 0, height_ = 0;
};

}  // namespace mimic
