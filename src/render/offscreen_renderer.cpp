#include "mimic/render/offscreen_renderer.h"

#include "gl_objects.h"

namespace mimic {

using namespace mimic::gl;

struct OffscreenRenderer::Output {
  Framebuffer fbo;
  Renderbuffer color;
};

namespace {

Status checkSize(int width, int height) {
  if (width < 1 || height < 1)
    return Error{"renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is empty"};
  GLint maxSize = 0, maxViewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, maxViewport);
  const int limit = std::min({int(maxSize), int(maxViewport[0]), int(maxViewport[1])});
  if (width > limit || height > limit)
    return Error{"renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                 " exceeds the driver's limit of " + std::to_string(limit)};
  return {};
}

}  // namespace

bool RenderOptions::validate(std::string* error) const {
  return SceneRendererOptions{samples, shaderDirectory}.validate(error);
}

Expected<std::unique_ptr<OffscreenRenderer>> OffscreenRenderer::create(
    int width, int height, const RenderOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{why};
  std::unique_ptr<OffscreenRenderer> self(new OffscreenRenderer());
  self->options_ = options;
  EglContextOptions contextOptions;
  contextOptions.platform = options.platform;
  Expected<std::unique_ptr<EglContext>> context = EglContext::create(contextOptions);
  if (!context) return context.error();
  self->context_ = std::move(*context);
  if (Status st = checkSize(width, height); !st) return st.error();
  Expected<std::unique_ptr<SceneRenderer>> scene =
      SceneRenderer::create(SceneRendererOptions{options.samples, options.shaderDirectory});
  if (!scene) return scene.error();
  self->scene_ = std::move(*scene);
  self->width_ = width;
  self->height_ = height;
  if (Status st = self->allocateOutput(); !st) return st.error();
  return self;
}

OffscreenRenderer::~OffscreenRenderer() {
  // GL objects are freed through the context they belong to.
  if (context_ && context_->makeCurrent()) {
    output_.reset();
    scene_.reset();
  }
  context_.reset();
}

Status OffscreenRenderer::allocateOutput() {
  auto out = std::make_unique<Output>();
  out->color = makeRenderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, out->color.get());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width_, height_);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  out->fbo = makeFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, out->fbo.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            out->color.get());
  Status st = checkFramebuffer("output (RGBA8)");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!st) return st;
  if (st = checkError("allocating the output buffer"); !st) return st;
  output_ = std::move(out);
  return {};
}

Status OffscreenRenderer::resize(int width, int height) {
  if (Status st = context_->makeCurrent(); !st) return st;
  if (Status st = checkSize(width, height); !st) return st;
  if (width == width_ && height == height_) return {};
  width_ = width;
  height_ = height;
  drawn_ = RenderOutputs{false, false, false, false};
  return allocateOutput();
}

Status OffscreenRenderer::draw(const RenderScene& scene, const RenderOutputs& outputs) {
  if (Status st = context_->makeCurrent(); !st) return st;
  drawn_ = RenderOutputs{false, false, false, false};
  if (outputs.color || outputs.linearColor) {
    const FrameTarget target{output_->fbo.get(), 0, 0, width_, height_};
    if (Status st = scene_->drawColor(scene, target); !st) return st;
  }
  if (outputs.depth || outputs.normals) {
    if (Status st = scene_->drawGeometry(scene, width_, height_, options_.normalSpace); !st)
      return st;
  }
  // One pass yields both its images, whichever of them was asked for.
  const bool color = outputs.color || outputs.linearColor;
  const bool geometry = outputs.depth || outputs.normals;
  drawn_ = RenderOutputs{color, color, geometry, geometry};
  return {};
}

void OffscreenRenderer::releaseContext() {
  context_->releaseCurrent();
}

void OffscreenRenderer::finish() {
  if (context_->makeCurrent()) glFinish();
}

Status OffscreenRenderer::readBack(const RenderOutputs& outputs, RenderResult* result) {
  if (Status st = context_->makeCurrent(); !st) return st;
  if ((outputs.color && !drawn_.color) || (outputs.linearColor && !drawn_.linearColor) ||
      (outputs.depth && !drawn_.depth) || (outputs.normals && !drawn_.normals))
    return Error{"readBack: asks for an output the last draw did not produce"};
  result->width = width_;
  result->height = height_;
  if (outputs.color) {
    result->rgba.resize(size_t(width_) * height_ * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, output_->fbo.get());
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, result->rgba.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    if (Status st = checkError("reading the colour image"); !st) return st;
    flipRows(&result->rgba, size_t(width_) * 4, size_t(height_));
  } else {
    result->rgba.clear();
  }
  if (outputs.linearColor) {
    if (Status st = scene_->readLinearColor(&result->linearRgba); !st) return st;
  } else {
    result->linearRgba.clear();
  }
  if (!outputs.depth) result->depth.clear();
  if (!outputs.normals) result->normals.clear();
  if (outputs.depth || outputs.normals)
    return scene_->readGeometry(outputs.depth ? &result->depth : nullptr,
                                outputs.normals ? &result->normals : nullptr);
  return {};
}

Status OffscreenRenderer::render(const RenderScene& scene, const RenderOutputs& outputs,
                                 RenderResult* result) {
  if (Status st = draw(scene, outputs); !st) return st;
  return readBack(outputs, result);
}

Expected<RenderResult> OffscreenRenderer::render(const RenderScene& scene,
                                                 const RenderOutputs& outputs) {
  RenderResult result;
  if (Status st = render(scene, outputs, &result); !st) return st.error();
  return result;
}

}  // namespace mimic
