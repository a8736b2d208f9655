#pragma once
// SceneRenderer: the OpenGL half of Mimic's renderer. It draws a RenderScene into a framebuffer
// the caller owns, knowing nothing of windows or EGL, so the offscreen renderer (with an EGL
// context) and the interactive viewer (with its window's context) draw the same pictures with
// the same shaders.
//
// Contract: create() and every later call need one and the same current OpenGL 3.3+ core
// context; the object must be destroyed while it is current. Errors (a shader that does not
// compile or link, with the driver's log; an incomplete framebuffer; a GL error; a scene that
// fails RenderScene::validate) come back as Error, never an abort.
//
// Passes. drawColor: background, mesh and overlays into an internal multisampled linear-light
// RGBA16F buffer the size of the target, resolved to a single-sample texture (readable with
// readLinearColor), then exposure and sRGB encoding into the target. drawGeometry: the mesh
// alone, single-sampled, into an internal RGBA32F buffer of unit normals and linear depth
// (readGeometry). Read-backs return rows top first (image order), not GL's bottom first.
//
// Buffers persist across frames: each draw re-uploads the mesh's vertex data (positions,
// normals, colours) into the existing buffers in place, and re-creates the index buffer only
// when the triangle list changes, so animating a mesh costs one vertex upload per frame.
// Normals are computed (area-weighted) when the mesh has none. The passes set the state they
// rely on (they disable culling, blending, scissor and stencil tests and GL_FRAMEBUFFER_SRGB:
// the target receives sRGB-encoded values); what they touch (program, VAO, framebuffer and
// texture bindings, depth test, blending, viewport) is left undefined afterwards.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/render/render_scene.h"
#include "mimic/util/expected.h"

namespace mimic {

enum class NormalSpace {
  World,  // Mimic's world frame
  View,   // camera frame: x right, y up, +z toward the viewer
};

struct SceneRendererOptions {
  int samples = 4;  // multisample count of the colour pass; 1 = none; clamped to GL_MAX_SAMPLES
  // Where shaders come from: a directory (strict), else ShaderLibrary::open()'s search.
  std::optional<std::filesystem::path> shaderDirectory;
  bool validate(std::string* error) const;
};

// Where drawColor's final image goes: a framebuffer object name (0 = the window's default
// framebuffer) and the viewport inside it, in pixels from its lower-left corner.
struct FrameTarget {
  unsigned int framebuffer = 0;
  int x = 0, y = 0, width = 0, height = 0;
};

class SceneRenderer {
 public:
  static Expected<std::unique_ptr<SceneRenderer>> create(const SceneRendererOptions& options = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  Status drawColor(const RenderScene& scene, const FrameTarget& target);
  Status drawGeometry(const RenderScene& scene, int width, int height, NormalSpace space);

  // The last drawColor's resolved linear colour (before exposure), RGBA, top row first.
  Status readLinearColor(std::vector<float>* rgba) const;
  // The last drawGeometry's linear depth (mm from the eye along the view direction; +inf where
  // no mesh is) and unit normals ((0,0,0) where no mesh is), top row first. Either may be null.
  Status readGeometry(std::vector<float>* depth, std::vector<glm::vec3>* normals) const;

  int samples() const;                      // the multisample count in use
  const std::string& shaderOrigin() const;  // ShaderLibrary::origin() of the shaders used
  // How many times the index buffer was (re)built: once per change of the triangle list, so an
  // animation of one mesh keeps it at 1.
  size_t topologyUploads() const;

 private:
  struct Impl;
  explicit SceneRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic
