#include "mimic/render/scene_renderer.h"

#include <cmath>
#include <memory>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "gl_objects.h"
#include "gpu_mesh.h"
#include "mimic/render/shader_library.h"
#include "overlay_batch.h"

namespace mimic {

using namespace mimic::gl;

namespace {

// frame.glsl's uniform block, std140: four-component members only, so no padding rules bite.
struct FrameBlock {
  glm::mat4 view;
  glm::mat4 projection;
  glm::vec4 eye;
  glm::vec4 viewport;
  glm::vec4 overlay;
};
static_assert(sizeof(FrameBlock) == 176, "FrameBlock must match frame.glsl's std140 layout");
constexpr GLuint kFrameBinding = 0;
constexpr GLuint kOverlayPosition = 0, kOverlayColor = 1, kOverlaySize = 2;

struct Programs {
  Program mesh, meshWireframe, geometry, background, post, line, marker;
};

struct StageFile {
  GLenum type;
  const char* name;
};

Expected<Program> buildProgram(const ShaderLibrary& library, const std::string& label,
                               const std::vector<StageFile>& files,
                               const std::vector<std::string>& defines = {}) {
  std::vector<ShaderStage> stages;
  for (const StageFile& f : files) {
    Expected<std::string> text = library.source(f.name, defines);
    if (!text) return withContext(text.error(), "shaders (" + library.origin() + ")");
    stages.push_back({f.type, f.name, std::move(*text)});
  }
  Expected<Program> program = linkProgram(label, stages);
  if (!program) return withContext(program.error(), "shaders (" + library.origin() + ")");
  const GLuint block = glGetUniformBlockIndex(program->get(), "Frame");
  if (block != GL_INVALID_INDEX) glUniformBlockBinding(program->get(), block, kFrameBinding);
  return program;
}

Expected<Programs> buildPrograms(const ShaderLibrary& lib) {
  constexpr GLenum V = GL_VERTEX_SHADER, G = GL_GEOMETRY_SHADER, F = GL_FRAGMENT_SHADER;
  struct Spec {
    Program Programs::*slot;
    const char* label;
    std::vector<StageFile> files;
    std::vector<std::string> defines;
  };
  const Spec specs[] = {
      {&Programs::mesh, "mesh", {{V, "mesh.vert.glsl"}, {F, "mesh.frag.glsl"}}, {}},
      {&Programs::meshWireframe,
       "mesh wireframe",
       {{V, "mesh.vert.glsl"}, {G, "mesh.geom.glsl"}, {F, "mesh.frag.glsl"}},
       {"WIREFRAME"}},
      {&Programs::geometry, "geometry", {{V, "mesh.vert.glsl"}, {F, "geometry.frag.glsl"}}, {}},
      {&Programs::background,
       "background",
       {{V, "fullscreen.vert.glsl"}, {F, "background.frag.glsl"}},
       {}},
      {&Programs::post, "post", {{V, "fullscreen.vert.glsl"}, {F, "post.frag.glsl"}}, {}},
      {&Programs::line,
       "line",
       {{V, "overlay.vert.glsl"}, {G, "line.geom.glsl"}, {F, "line.frag.glsl"}},
       {}},
      {&Programs::marker,
       "marker",
       {{V, "overlay.vert.glsl"}, {G, "marker.geom.glsl"}, {F, "marker.frag.glsl"}},
       {}},
  };
  Programs programs;
  for (const Spec& spec : specs) {
    Expected<Program> p = buildProgram(lib, spec.label, spec.files, spec.defines);
    if (!p) return p.error();
    programs.*spec.slot = std::move(*p);
  }
  return programs;
}

// The multisampled buffers the colour pass draws into, and the texture they resolve to.
struct ColorTargets {
  int width = 0, height = 0;
  Framebuffer msaa, resolved;
  Renderbuffer msaaColor, msaaDepth;
  Texture resolvedColor;
};

// The single-sample normal + depth buffer of the geometry pass.
struct GeometryTargets {
  int width = 0, height = 0;
  Framebuffer fbo;
  Texture data;
  Renderbuffer depth;
};

Texture makeTexture2D(GLenum internalFormat, int width, int height) {
  Texture t = makeTexture();
  glBindTexture(GL_TEXTURE_2D, t.get());
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internalFormat), width, height, 0, GL_RGBA, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  return t;
}

Renderbuffer makeRenderbuffer(GLenum internalFormat, int samples, int width, int height) {
  Renderbuffer r = gl::makeRenderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, r.get());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, internalFormat,
                                   width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  return r;
}

// Light directions in world space: camera-relative rigs turn with the view.
glm::vec3 worldDirection(const glm::vec3& direction, const Lights& lights, const glm::mat4& view) {
  const glm::vec3 d =
      lights.cameraRelative ? glm::transpose(glm::mat3(view)) * direction : direction;
  const float len = glm::length(d);
  return len > 0.0f ? d / len : glm::vec3(0.0f, 0.0f, 1.0f);
}

// State a host (the viewer, Dear ImGui) may have left that would change what the passes draw.
void resetState() {
  glDisable(GL_CULL_FACE);  // two-sided: open meshes show their inside
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);  // the post pass encodes sRGB itself
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
}

void setMaterial(const Program& p, const SkinMaterial& m) {
  glUniform3fv(p.uniform("uAlbedo"), 1, glm::value_ptr(srgbToLinear(m.albedo)));
  glUniform1f(p.uniform("uSubsurface"), m.subsurface);
  glUniform1f(p.uniform("uRoughness"), m.roughness);
  glUniform1f(p.uniform("uF0"), 0.056f * m.specular);
}

float overlayDepthOffset(const RenderScene& scene) {
  if (scene.overlayDepthOffset) return *scene.overlayDepthOffset;
  if (scene.mesh && !scene.mesh->positions.empty())
    return 0.01f * glm::length(boundingBox(scene.mesh->positions).size());
  return 0.01f * glm::length(scene.camera.target - scene.camera.eye);
}

}  // namespace

struct SceneRenderer::Impl {
  std::string shaderOrigin;
  int samples = 1;
  Programs programs;
  Buffer frameBuffer = makeBuffer();  // the uniform block's storage
  GpuMesh mesh;
  // Each interior (RenderScene::interiors) as a mesh of its own: the skin's vertices it uses
  // and its own, with its own normals and its shade as vertex colours. Kept across frames (the
  // viewer's mouth every frame); interiors[k] draws scene.interiors[k] while k < interiorCount.
  std::vector<std::unique_ptr<GpuMesh>> interiors;
  size_t interiorCount = 0;
  TriMesh interiorMesh;
  std::vector<glm::vec3> interiorShade;
  std::vector<uint32_t> interiorRemap;
  Buffer overlayBuffer = makeBuffer();
  VertexArray overlayVao = makeVertexArray();
  VertexArray emptyVao = makeVertexArray();  // core profile draws need a bound VAO
  ColorTargets color;
  GeometryTargets geometry;
  std::vector<glm::vec3> linearColors;

  void initOverlayVao();
  Status ensureColorTargets(int width, int height);
  Status ensureGeometryTargets(int width, int height);
  void uploadFrame(const RenderScene& scene, int width, int height);
  void uploadMesh(const RenderScene& scene);
  void uploadInterior(const TriMesh& skin, const InteriorSurface& in, GpuMesh* out);
  void drawInteriors(const Program* p, const RenderScene& scene) const;
  void drawBackground(const RenderScene& scene);
  void drawShadedMesh(const RenderScene& scene);
  void drawOverlays(const RenderScene& scene);
  void drawPost(const RenderScene& scene, const FrameTarget& target);
};

void SceneRenderer::Impl::initOverlayVao() {
  glBindVertexArray(overlayVao.get());
  glBindBuffer(GL_ARRAY_BUFFER, overlayBuffer.get());
  constexpr GLsizei stride = sizeof(OverlayVertex);
  glVertexAttribPointer(kOverlayPosition, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(OverlayVertex, position)));
  glVertexAttribPointer(kOverlayColor, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(OverlayVertex, color)));
  glVertexAttribPointer(kOverlaySize, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(OverlayVertex, size)));
  for (GLuint a : {kOverlayPosition, kOverlayColor, kOverlaySize}) glEnableVertexAttribArray(a);
  glBindVertexArray(0);
}

Status SceneRenderer::Impl::ensureColorTargets(int width, int height) {
  if (color.width == width && color.height == height) return {};
  ColorTargets t;
  t.width = width;
  t.height = height;
  t.msaaColor = makeRenderbuffer(GL_RGBA16F, samples, width, height);
  t.msaaDepth = makeRenderbuffer(GL_DEPTH_COMPONENT24, samples, width, height);
  t.msaa = makeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.msaa.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            t.msaaColor.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                            t.msaaDepth.get());
  if (Status st = checkFramebuffer("colour pass (multisampled RGBA16F + depth)"); !st) return st;
  t.resolvedColor = makeTexture2D(GL_RGBA16F, width, height);
  t.resolved = makeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.resolved.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.resolvedColor.get(),
                         0);
  if (Status st = checkFramebuffer("colour pass (resolved RGBA16F)"); !st) return st;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (Status st = checkError("allocating the colour pass buffers"); !st) return st;
  color = std::move(t);
  return {};
}

Status SceneRenderer::Impl::ensureGeometryTargets(int width, int height) {
  if (geometry.width == width && geometry.height == height) return {};
  GeometryTargets t;
  t.width = width;
  t.height = height;
  t.data = makeTexture2D(GL_RGBA32F, width, height);
  t.depth = makeRenderbuffer(GL_DEPTH_COMPONENT24, 0, width, height);
  t.fbo = makeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.data.get(), 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth.get());
  if (Status st = checkFramebuffer("geometry pass (RGBA32F + depth)"); !st) return st;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (Status st = checkError("allocating the geometry pass buffers"); !st) return st;
  geometry = std::move(t);
  return {};
}

void SceneRenderer::Impl::uploadFrame(const RenderScene& scene, int width, int height) {
  FrameBlock block;
  block.view = scene.camera.viewMatrix();
  block.projection = scene.camera.projectionMatrix(float(width) / float(height));
  block.eye = glm::vec4(scene.camera.eye, 1.0f);
  block.viewport =
      glm::vec4(float(width), float(height), 1.0f / float(width), 1.0f / float(height));
  block.overlay = glm::vec4(overlayDepthOffset(scene), 0.0f, 0.0f, 0.0f);
  glBindBuffer(GL_UNIFORM_BUFFER, frameBuffer.get());
  glBufferData(GL_UNIFORM_BUFFER, sizeof block, &block, GL_STREAM_DRAW);
  glBindBufferBase(GL_UNIFORM_BUFFER, kFrameBinding, frameBuffer.get());
}

void SceneRenderer::Impl::uploadMesh(const RenderScene& scene) {
  if (!scene.mesh) return;
  linearColors.resize(scene.vertexColors.size());
  for (size_t i = 0; i < linearColors.size(); ++i)
    linearColors[i] = srgbToLinear(scene.vertexColors[i]);
  mesh.upload(*scene.mesh, linearColors);
  interiorCount = scene.interiors.size();
  while (interiors.size() < interiorCount) interiors.push_back(std::make_unique<GpuMesh>());
  for (size_t k = 0; k < interiorCount; ++k)
    uploadInterior(*scene.mesh, scene.interiors[k], interiors[k].get());
}

void SceneRenderer::Impl::uploadInterior(const TriMesh& skin, const InteriorSurface& in,
                                         GpuMesh* out) {
  const size_t n = skin.positions.size();
  constexpr uint32_t kUnused = ~0u;
  interiorRemap.assign(n + in.positions.size(), kUnused);
  interiorMesh.positions.clear();
  interiorMesh.triangles.resize(in.triangles.size());
  interiorShade.clear();
  for (size_t t = 0; t < in.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = in.triangles[t][size_t(k)];
      if (interiorRemap[v] == kUnused) {
        interiorRemap[v] = uint32_t(interiorMesh.positions.size());
        interiorMesh.positions.push_back(v < n ? skin.positions[v] : in.positions[v - n]);
        const float shade = v < n || in.shade.empty() ? 1.0f : in.shade[v - n];
        interiorShade.push_back(glm::vec3(shade));  // a linear factor, not a colour
      }
      interiorMesh.triangles[t][size_t(k)] = interiorRemap[v];
    }
  out->upload(interiorMesh, interiorShade);  // normals from its own triangles
}

// With `p` set, each interior gets its material first (the colour pass); without, the bound
// program draws them all alike (the geometry pass).
void SceneRenderer::Impl::drawInteriors(const Program* p, const RenderScene& scene) const {
  for (size_t k = 0; k < interiorCount; ++k) {
    if (scene.interiors[k].triangles.empty()) continue;
    if (p) setMaterial(*p, scene.interiors[k].material);
    interiors[k]->draw();
  }
}

void SceneRenderer::Impl::drawBackground(const RenderScene& scene) {
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glUseProgram(programs.background.get());
  glUniform3fv(programs.background.uniform("uTop"), 1,
               glm::value_ptr(srgbToLinear(scene.backgroundTop)));
  glUniform3fv(programs.background.uniform("uBottom"), 1,
               glm::value_ptr(srgbToLinear(scene.backgroundBottom)));
  glBindVertexArray(emptyVao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthMask(GL_TRUE);
}

void SceneRenderer::Impl::drawShadedMesh(const RenderScene& scene) {
  if (!scene.mesh) return;
  const Program& p = scene.wireframe ? programs.meshWireframe : programs.mesh;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glUseProgram(p.get());
  setMaterial(p, scene.material);
  const glm::mat4 view = scene.camera.viewMatrix();
  const Lights& lights = scene.lights;
  glm::vec3 directions[3], radiance[3];
  const DirectionalLight* rig[3] = {&lights.key, &lights.fill, &lights.rim};
  for (int i = 0; i < 3; ++i) {
    directions[i] = worldDirection(rig[i]->direction, lights, view);
    radiance[i] = srgbToLinear(rig[i]->color) * rig[i]->intensity;
  }
  glUniform3fv(p.uniform("uLightDir"), 3, glm::value_ptr(directions[0]));
  glUniform3fv(p.uniform("uLightRadiance"), 3, glm::value_ptr(radiance[0]));
  glUniform3fv(p.uniform("uSkyColor"), 1,
               glm::value_ptr(srgbToLinear(lights.skyColor) * lights.ambientIntensity));
  glUniform3fv(p.uniform("uGroundColor"), 1,
               glm::value_ptr(srgbToLinear(lights.groundColor) * lights.ambientIntensity));
  if (scene.wireframe) {
    glUniform3fv(p.uniform("uWireColor"), 1, glm::value_ptr(srgbToLinear(scene.wireColor)));
    glUniform1f(p.uniform("uWireWidth"), scene.wireWidthPixels);
  }
  mesh.draw();
  drawInteriors(&p, scene);
}

void SceneRenderer::Impl::drawOverlays(const RenderScene& scene) {
  const OverlayBatch batch = buildOverlayBatch(scene);
  if (batch.vertices.empty()) return;
  glBindBuffer(GL_ARRAY_BUFFER, overlayBuffer.get());
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(batch.vertices.size() * sizeof(OverlayVertex)),
               batch.vertices.data(), GL_STREAM_DRAW);
  glBindVertexArray(overlayVao.get());
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  // Overlays test against the mesh but do not write depth: a segment's soft rim would
  // otherwise hide the next segment's start where they overlap at a joint.
  glDepthMask(GL_FALSE);
  for (int onTop = 0; onTop < 2; ++onTop) {
    if (onTop)
      glDisable(GL_DEPTH_TEST);
    else
      glEnable(GL_DEPTH_TEST);
    glUseProgram(programs.line.get());
    glDrawArrays(GL_LINES, batch.lines[onTop].first, batch.lines[onTop].count);
    glUseProgram(programs.marker.get());
    glDrawArrays(GL_POINTS, batch.markers[onTop].first, batch.markers[onTop].count);
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glBindVertexArray(0);
}

void SceneRenderer::Impl::drawPost(const RenderScene& scene, const FrameTarget& target) {
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  glViewport(target.x, target.y, target.width, target.height);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(programs.post.get());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, color.resolvedColor.get());
  glUniform1i(programs.post.uniform("uHdr"), 0);
  glUniform1f(programs.post.uniform("uExposure"), scene.exposure);
  glUniform2i(programs.post.uniform("uOrigin"), target.x, target.y);
  glBindVertexArray(emptyVao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
}

bool SceneRendererOptions::validate(std::string* error) const {
  if (samples < 1 || samples > 64) {
    if (error) *error = "renderer: samples must be in [1, 64]";
    return false;
  }
  return true;
}

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SceneRenderer::~SceneRenderer() = default;

Expected<std::unique_ptr<SceneRenderer>> SceneRenderer::create(
    const SceneRendererOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{why};
  Expected<ShaderLibrary> library = options.shaderDirectory
                                        ? ShaderLibrary::open(*options.shaderDirectory)
                                        : ShaderLibrary::open();
  if (!library) return library.error();
  auto impl = std::make_unique<Impl>();
  impl->shaderOrigin = library->origin();
  Expected<Programs> programs = buildPrograms(*library);
  if (!programs) return programs.error();
  impl->programs = std::move(*programs);
  GLint maxSamples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  impl->samples = std::max(1, std::min(options.samples, int(maxSamples)));
  impl->initOverlayVao();
  if (Status st = checkError("creating the renderer"); !st) return st.error();
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(impl)));
}

Status SceneRenderer::drawColor(const RenderScene& scene, const FrameTarget& target) {
  if (target.width < 1 || target.height < 1) return Error{"drawColor: empty target viewport"};
  if (Status st = scene.validate(); !st) return st;
  Impl& m = *impl_;
  if (Status st = m.ensureColorTargets(target.width, target.height); !st) return st;
  m.uploadFrame(scene, target.width, target.height);
  m.uploadMesh(scene);
  glBindFramebuffer(GL_FRAMEBUFFER, m.color.msaa.get());
  glViewport(0, 0, target.width, target.height);
  resetState();
  glClear(GL_DEPTH_BUFFER_BIT);
  m.drawBackground(scene);
  m.drawShadedMesh(scene);
  m.drawOverlays(scene);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.color.msaa.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.color.resolved.get());
  glBlitFramebuffer(0, 0, target.width, target.height, 0, 0, target.width, target.height,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  m.drawPost(scene, target);
  glUseProgram(0);
  return checkError("drawing the colour pass");
}

Status SceneRenderer::drawGeometry(const RenderScene& scene, int width, int height,
                                   NormalSpace space) {
  if (width < 1 || height < 1) return Error{"drawGeometry: empty size"};
  if (Status st = scene.validate(); !st) return st;
  Impl& m = *impl_;
  if (Status st = m.ensureGeometryTargets(width, height); !st) return st;
  m.uploadFrame(scene, width, height);
  m.uploadMesh(scene);
  glBindFramebuffer(GL_FRAMEBUFFER, m.geometry.fbo.get());
  glViewport(0, 0, width, height);
  resetState();
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClearColor(0.0f, 0.0f, 0.0f, -1.0f);  // w < 0: no surface
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (scene.mesh) {
    const Program& p = m.programs.geometry;
    glUseProgram(p.get());
    const glm::mat3 toOutput =
        space == NormalSpace::View ? glm::mat3(scene.camera.viewMatrix()) : glm::mat3(1.0f);
    glUniformMatrix3fv(p.uniform("uNormalToOutput"), 1, GL_FALSE, glm::value_ptr(toOutput));
    m.mesh.draw();
    m.drawInteriors(nullptr, scene);
    glUseProgram(0);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return checkError("drawing the geometry pass");
}

Status SceneRenderer::readLinearColor(std::vector<float>* rgba) const {
  const ColorTargets& t = impl_->color;
  if (!t.resolved) return Error{"readLinearColor: nothing drawn yet"};
  rgba->resize(size_t(t.width) * t.height * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, t.resolved.get());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, t.width, t.height, GL_RGBA, GL_FLOAT, rgba->data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  flipRows(rgba, size_t(t.width) * 4, size_t(t.height));
  return checkError("reading the linear colour");
}

Status SceneRenderer::readGeometry(std::vector<float>* depth,
                                   std::vector<glm::vec3>* normals) const {
  const GeometryTargets& t = impl_->geometry;
  if (!t.fbo) return Error{"readGeometry: nothing drawn yet"};
  const size_t count = size_t(t.width) * t.height;
  std::vector<glm::vec4> data(count);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, t.fbo.get());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, t.width, t.height, GL_RGBA, GL_FLOAT, data.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  if (Status st = checkError("reading the geometry pass"); !st) return st;
  flipRows(&data, size_t(t.width), size_t(t.height));
  if (depth) {
    depth->resize(count);
    for (size_t i = 0; i < count; ++i) (*depth)[i] = data[i].w < 0.0f ? INFINITY : data[i].w;
  }
  if (normals) {
    normals->resize(count);
    for (size_t i = 0; i < count; ++i)
      (*normals)[i] = data[i].w < 0.0f ? glm::vec3(0.0f) : glm::vec3(data[i]);
  }
  return {};
}

int SceneRenderer::samples() const {
  return impl_->samples;
}
size_t SceneRenderer::topologyUploads() const {
  return impl_->mesh.indexUploads();
}

const std::string& SceneRenderer::shaderOrigin() const {
  return impl_->shaderOrigin;
}

}  // namespace mimic
