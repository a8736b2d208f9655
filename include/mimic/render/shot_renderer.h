#pragma once
// ShotRenderer: the frames of a scene as image files, the work of `mimic render` (and of its
// benchmark, so both measure the same path): FrameEvaluator (curves -> simulated skin ->
// wrinkle bulges -> normals) -> OffscreenRenderer -> PNG or OpenEXR.
//
// Contract: create() takes over an evaluator and makes an offscreen renderer of the given size
// (EGL; an Error when there is none). The camera and lights are the scene's (sceneCamera,
// sceneLights), the camera aimed at the rest face's bounding box, so the view stays fixed
// while the face moves. renderFrame() evaluates one frame and draws it, producing what the
// format needs: PNG the 8-bit sRGB colour; OpenEXR the linear colour, the depth and the world
// space normals (exr_io.h). writeFrame() writes the last rendered frame atomically, creating
// the file's directory first. Every failure is an Error naming the frame or file; a failed
// frame leaves the renderer usable for the next. Images are deterministic: a frame's bytes do
// not depend on which frames were rendered before (FrameEvaluator's contract, and the renderer
// gives the same pixels for the same mesh). One thread at a time.

#include <filesystem>
#include <memory>
#include <optional>

#include "mimic/anim/frame_evaluator.h"
#include "mimic/anim/output_pattern.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/render/camera.h"
#include "mimic/render/offscreen_renderer.h"
#include "mimic/render/render_scene.h"
#include "mimic/util/expected.h"

namespace mimic {

struct ShotRenderOptions {
  int width = 1280, height = 720;  // pixels, 1..16384
  int samples = 4;                 // colour multisampling, 1..16
  ImageFormat format = ImageFormat::Png;
  RenderOptions render;  // its samples are replaced by `samples`
  Status validate() const;
};

// Wall-clock seconds of one frame, per stage.
struct ShotFrameTimings {
  FrameTimings evaluation;  // simulation (with warm-up frames), bulge, normals
  double draw = 0.0;        // GPU passes, waited for
  double readBack = 0.0;    // images copied to memory
  double write = 0.0;       // encoding and writing the file
  double total() const {
    return evaluation.simulation + evaluation.bulge + evaluation.normals + draw + readBack + write;
  }
};

struct ShotFrame {
  FrameResult evaluated;
  RenderResult image;
  ShotFrameTimings timings;
};

class ShotRenderer {
 public:
  static Expected<std::unique_ptr<ShotRenderer>> create(FrameEvaluator evaluator,
                                                        const ShotRenderOptions& options);

  // Frame n into `out` (storage reused). Errors: a frame before the scene's first, a failed
  // bulge pass, a GL error.
  Status renderFrame(int frame, ShotFrame* out);
  // `frame` (from renderFrame) to `path` in the options' format; creates the parent directory
  // and records the time in frame->timings.write.
  Status writeFrame(const std::filesystem::path& path, ShotFrame* frame);

  const Camera& camera() const { return camera_; }
  const ShotRenderOptions& options() const { return options_; }
  const FrameEvaluator& evaluator() const { return evaluator_; }
  const OffscreenRenderer& renderer() const { return *renderer_; }

 private:
  ShotRenderer(FrameEvaluator evaluator, const ShotRenderOptions& options)
      : evaluator_(std::move(evaluator)), options_(options) {}

  FrameEvaluator evaluator_;
  ShotRenderOptions options_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  Camera camera_;
  TriMesh mesh_;                       // the frame's mesh, storage reused
  std::optional<MouthCavity> cavity_;  // behind the lips, from the evaluator's rest mesh
  InteriorSurface mouth_;              // the cavity placed for the frame, storage reused
};

}  // namespace mimic
