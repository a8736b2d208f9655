#include "mimic/render/shot_renderer.h"

#include <chrono>
#include <string>
#include <system_error>

#include "mimic/mask/mouth_cavity.h"
#include "mimic/render/exr_io.h"
#include "mimic/render/png_io.h"
#include "mimic/render/scene_view.h"

namespace mimic {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

RenderOutputs outputsFor(ImageFormat format) {
  RenderOutputs o;
  o.color = format == ImageFormat::Png;
  o.linearColor = o.depth = o.normals = format == ImageFormat::Exr;
  return o;
}

std::string frameName(int frame) {
  return "frame " + std::to_string(frame);
}

}  // namespace

Status ShotRenderOptions::validate() const {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    return Error{"image size " + std::to_string(width) + "x" + std::to_string(height) +
                 ": width and height must be in 1..16384"};
  if (samples < 1 || samples > 16)
    return Error{"samples: must be in 1..16, not " + std::to_string(samples)};
  return {};
}

Expected<std::unique_ptr<ShotRenderer>> ShotRenderer::create(FrameEvaluator evaluator,
                                                             const ShotRenderOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  std::unique_ptr<ShotRenderer> shot(new ShotRenderer(std::move(evaluator), options));
  RenderOptions render = options.render;
  render.samples = options.samples;
  Expected<std::unique_ptr<OffscreenRenderer>> renderer =
      OffscreenRenderer::create(options.width, options.height, render);
  if (!renderer) return withContext(renderer.error(), "cannot render");
  shot->renderer_ = std::move(*renderer);
  Expected<MouthCavity> cavity = MouthCavity::create(shot->evaluator_.restMesh());
  if (!cavity) return cavity.error();
  shot->cavity_.emplace(std::move(*cavity));
  const float aspect = float(options.width) / float(options.height);
  shot->camera_ = sceneCamera(shot->evaluator_.scene().camera,
                              boundingBox(shot->evaluator_.restMesh().mesh.positions), aspect);
  return shot;
}

Status ShotRenderer::renderFrame(int frame, ShotFrame* out) {
  out->timings = {};
  if (Status st = evaluator_.evaluate(frame, &out->evaluated); !st) return st;
  out->timings.evaluation = out->evaluated.timings;
  evaluator_.meshOf(out->evaluated, &mesh_);

  RenderScene scene;
  scene.mesh = &mesh_;
  setMouthInterior(*cavity_, mesh_.positions, &mouth_);  // behind the lips' opening
  scene.interiors = {&mouth_, 1};
  scene.camera = camera_;
  scene.lights = sceneLights(evaluator_.scene().lights);
  const RenderOutputs outputs = outputsFor(options_.format);
  Clock::time_point start = Clock::now();
  if (Status st = renderer_->draw(scene, outputs); !st)
    return withContext(st.error(), frameName(frame));
  renderer_->finish();
  out->timings.draw = secondsSince(start);
  start = Clock::now();
  if (Status st = renderer_->readBack(outputs, &out->image); !st)
    return withContext(st.error(), frameName(frame));
  out->timings.readBack = secondsSince(start);
  return {};
}

Status ShotRenderer::writeFrame(const std::filesystem::path& path, ShotFrame* frame) {
  const Clock::time_point start = Clock::now();
  if (const std::filesystem::path dir = path.parent_path(); !dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return Error{dir.string() + ": cannot create the directory: " + ec.message()};
  }
  Status st;
  if (options_.format == ImageFormat::Png) {
    st = writePng(path, frame->image.width, frame->image.height, frame->image.rgba);
  } else {
    ExrWriteOptions exr;
    exr.camera = camera_;
    exr.framesPerSecond = evaluator_.scene().fps;
    exr.normalSpace = options_.render.normalSpace;
    exr.comments = "Mimic frame " + std::to_string(frame->evaluated.frame);
    st = writeExr(path, frame->image, exr);
  }
  frame->timings.write = secondsSince(start);
  return st;
}

}  // namespace mimic
