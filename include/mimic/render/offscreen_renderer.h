#pragma once
// OffscreenRenderer: renders RenderScenes to images in memory, with no window and no display
// server (EGL surfaceless; see egl_context.h), for tests, `mimic snapshot` and batch rendering.
//
// Contract: create() makes an EGL context, compiles the shaders (SceneRenderer) and allocates
// the output buffers; any failure is an Error (no EGL display, no context, a shader compile
// or link error with the driver's log, an incomplete framebuffer). One renderer is used by one
// thread at a time; each call makes its context current on the calling thread, and stays so:
// to move a renderer to another thread, call releaseContext() on the old one first (else the
// new thread's calls fail: a context is current on one thread at most). Reusing one
// renderer for many frames keeps every GPU buffer: a new frame of an animated mesh uploads only
// its vertex data (SceneRenderer).
//
// Outputs (RenderResult), all width x height, top row first:
//  - rgba: 8-bit sRGB colour, alpha 255 (the background is opaque);
//  - linearRgba: the same picture in linear light, before exposure (for OpenEXR beauty);
//  - depth: linear depth in mm, the distance from the eye along the view direction (not the
//    Euclidean distance, not the nonlinear z-buffer value); +infinity where no mesh is;
//  - normals: unit surface normals of the mesh (front side facing the viewer) in world or view
//    space (RenderOptions::normalSpace); (0, 0, 0) where no mesh is.
// Colour is multisampled; depth and normals are single-sampled (one surface per pixel, no
// blending across silhouettes) and show the mesh only, without background or overlays.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/render/egl_context.h"
#include "mimic/render/render_scene.h"
#include "mimic/render/scene_renderer.h"
#include "mimic/util/expected.h"

namespace mimic {

struct RenderOptions {
  int samples = 4;  // multisample anti-aliasing of the colour image; 1 = none
  std::optional<std::filesystem::path> shaderDirectory;  // see ShaderLibrary
  EglPlatform platform = EglPlatform::Automatic;
  NormalSpace normalSpace = NormalSpace::World;
  bool validate(std::string* error) const;
};

// Which images a render produces; colour alone is the cheapest.
struct RenderOutputs {
  bool color = true;
  bool linearColor = false;
  bool depth = false;
  bool normals = false;
  static RenderOutputs all() { return {true, true, true, true}; }
};

struct RenderResult {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
  std::vector<float> linearRgba;
  std::vector<float> depth;
  std::vector<glm::vec3> normals;
  size_t pixel(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

class OffscreenRenderer {
 public:
  static Expected<std::unique_ptr<OffscreenRenderer>> create(int width, int height,
                                                             const RenderOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // draw() then readBack().
  Expected<RenderResult> render(const RenderScene& scene, const RenderOutputs& outputs = {});
  // The same into `result`, reusing its storage (frame after frame without reallocation).
  Status render(const RenderScene& scene, const RenderOutputs& outputs, RenderResult* result);

  // The two halves, for timing or for overlapping CPU work with the GPU: draw() queues the
  // passes `outputs` needs; finish() waits for them; readBack() copies the images out (and
  // waits too). readBack() must ask for no output that the last draw() did not produce.
  Status draw(const RenderScene& scene, const RenderOutputs& outputs = {});
  void finish();
  Status readBack(const RenderOutputs& outputs, RenderResult* result);

  // Unbinds the context from the calling thread, so that another thread may use the renderer.
  void releaseContext();

  // New output size; the next draw reallocates the buffers.
  Status resize(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return scene_->samples(); }
  const EglContext& context() const { return *context_; }
  const std::string& shaderOrigin() const { return scene_->shaderOrigin(); }
  size_t topologyUploads() const { return scene_->topologyUploads(); }  // see SceneRenderer

 private:
  OffscreenRenderer() = default;
  Status allocateOutput();

  std::unique_ptr<EglContext> context_;  // destroyed last
  std::unique_ptr<SceneRenderer> scene_;
  struct Output;
  std::unique_ptr<Output> output_;  // the RGBA8 framebuffer drawColor ends in
  RenderOptions options_;
  RenderOutputs drawn_;  // what the last draw() produced
  int width_ = 0, height_ = 0;
};

}  // namespace mimic
