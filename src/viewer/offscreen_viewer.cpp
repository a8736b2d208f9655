#include <algorithm>
#include <cstring>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <imgui.h>

#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_keys.h"

namespace mimic {

Expected<std::unique_ptr<OffscreenViewer>> OffscreenViewer::create(ViewerDocument document,
                                                                   int width, int height,
                                                                   const ViewerOptions& options) {
  if (width < 320 || height < 240 || width > 8192 || height > 8192)
    return Error{"viewer size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is outside 320x240 .. 8192x8192"};
  std::unique_ptr<OffscreenViewer> v(new OffscreenViewer());
  Expected<std::unique_ptr<EglContext>> context = EglContext::create();
  if (!context) return context.error();
  v->context_ = std::move(*context);
  v->width_ = width;
  v->height_ = height;
  glGenFramebuffers(1, &v->framebuffer_);
  glGenRenderbuffers(1, &v->colour_);
  glGenRenderbuffers(1, &v->depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, v->colour_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, v->depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, v->framebuffer_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, v->colour_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            v->depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Error{"the viewer's offscreen framebuffer is incomplete"};
  Expected<std::unique_ptr<Viewer>> viewer = Viewer::create(std::move(document), options);
  if (!viewer) return viewer.error();
  v->viewer_ = std::move(*viewer);
  ImGuiIO& io = ImGui::GetIO();
  io.BackendPlatformName = "mimic_offscreen";
  mapKeysLikeGlfwBackend(io);
  return v;
}

OffscreenViewer::~OffscreenViewer() {
  if (!context_) return;
  (void)context_->makeCurrent();
  viewer_.reset();
  if (framebuffer_) glDeleteFramebuffers(1, &framebuffer_);
  if (colour_) glDeleteRenderbuffers(1, &colour_);
  if (depth_) glDeleteRenderbuffers(1, &depth_);
}

Status OffscreenViewer::frame(double elapsed, const OffscreenMouse& mouse) {
  return frame(elapsed, mouse, OffscreenKeyboard{});
}

Status OffscreenViewer::frame(double elapsed, const OffscreenMouse& mouse,
                              const OffscreenKeyboard& keys) {
  if (Status st = context_->makeCurrent(); !st) return st;
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(width_), float(height_));
  io.DisplayFramebufferScale = ImVec2(1.0f, 1.0f);
  // ImGui needs a positive step even when the script's clock stands still.
  io.DeltaTime = float(std::max(elapsed, 1e-4));
  io.MousePos = mouse.x < 0.0f ? ImVec2(-FLT_MAX, -FLT_MAX) : ImVec2(mouse.x, mouse.y);
  for (int b = 0; b < 3; ++b) io.MouseDown[b] = mouse.down[b];
  io.MouseWheel = mouse.wheel;
  // A shift-drag holds the left shift key.
  std::vector<int> held = keys.held;
  if (mouse.shift) held.push_back(glfwKeysOf(hid::KeyChord{.key = "", .shift = true}).front());
  feedKeysLikeGlfwBackend(io, held);
  if (!keys.text.empty()) io.AddInputCharactersUTF8(keys.text.c_str());
  FrameTarget target;
  target.framebuffer = framebuffer_;
  target.width = width_;
  target.height = height_;
  return viewer_->frame(elapsed, target);
}

Expected<RgbaImage> OffscreenViewer::readPixels() const {
  if (Status st = context_->makeCurrent(); !st) return st.error();
  RgbaImage image;
  image.width = width_;
  image.height = height_;
  image.rgba.resize(size_t(width_) * size_t(height_) * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"reading the viewer's pixels failed (GL error " + std::to_string(e) + ")"};
  // GL's rows are bottom first; images are top first.
  const size_t row = size_t(width_) * 4;
  std::vector<uint8_t> swap(row);
  for (int y = 0; y < height_ / 2; ++y) {
    uint8_t* a = image.rgba.data() + size_t(y) * row;
    uint8_t* b = image.rgba.data() + size_t(height_ - 1 - y) * row;
    std::memcpy(swap.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, swap.data(), row);
  }
  for (size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  return image;
}

}  // namespace mimic
