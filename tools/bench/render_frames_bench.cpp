// Frames per second of `mimic render` on the default face at 1280x720, through the same code
// path as the command (ShotRenderer: FrameEvaluator -> OffscreenRenderer -> PNG or OpenEXR
// file), with the per-stage times of a frame reported as counters (milliseconds per frame):
// simulation (one frame of the spring mesh), bulge (the wrinkle pass), normals, draw (GPU
// passes, waited for), read-back and write (encoding plus the atomic file write).
//
// The shot: 24 fps, the brows rise and the smile comes in over the first second while the age
// goes from 30 to 70; each iteration renders the next frame (no warm-up frames), wrapping
// after 240 frames (one rewind to the start, amortised). On a CPU-only machine the renderer
// is Mesa's llvmpipe (LP_NUM_THREADS threads). Time is wall-clock; with
// --benchmark_counters_tabular=true the counters line up. CPU time is the whole process's.
//
//   build/tools/bench/render_frames_bench --benchmark_min_time=10

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "mimic/anim/frame_evaluator.h"
#include "mimic/anim/scene.h"
#include "mimic/mask/mask_io.h"
#include "mimic/render/shot_renderer.h"

namespace {

using namespace mimic;

constexpr const char* kShot = R"({
  "format": "mimic-scene", "version": 1, "fps": 24.0, "frames": [1, 240],
  "channels": [
    {"target": "action:frontalis_inner_l", "keys": [{"t": 0.0, "v": 0.0}, {"t": 1.0, "v": 1.0}]},
    {"target": "action:frontalis_inner_r", "keys": [{"t": 0.0, "v": 0.0}, {"t": 1.0, "v": 1.0}]},
    {"target": "action:zygomatic_major_l", "keys": [{"t": 0.0, "v": 0.0}, {"t": 1.0, "v": 0.8}]},
    {"target": "action:zygomatic_major_r", "keys": [{"t": 0.0, "v": 0.0}, {"t": 1.0, "v": 0.8}]},
    {"target": "age", "keys": [{"t": 0.0, "v": 30.0}, {"t": 10.0, "v": 70.0}]}
  ]
})";

struct Shot {
  std::unique_ptr<ShotRenderer> renderer;
  std::filesystem::path file;
  int next = 1;
  std::string error;
};

Shot makeShot(ImageFormat format) {
  Shot s;
  Expected<Scene> scene = parseScene(kShot, "bench shot", ".");
  if (!scene) {
    s.error = scene.error().message;
    return s;
  }
  Expected<FrameEvaluator> evaluator = FrameEvaluator::create(*scene, referenceMask());
  if (!evaluator) {
    s.error = evaluator.error().message;
    return s;
  }
  ShotRenderOptions options;
  options.format = format;  // 1280x720, 4 samples: the command's defaults
  Expected<std::unique_ptr<ShotRenderer>> r = ShotRenderer::create(std::move(*evaluator), options);
  if (!r) {
    s.error = r.error().message;
    return s;
  }
  s.renderer = std::move(*r);
  s.file = std::filesystem::temp_directory_path() /
           ("mimic_render_frames_bench_" + std::to_string(getpid()) + "." + toString(format));
  const MaskMesh& mesh = s.renderer->evaluator().restMesh();
  std::fprintf(stderr, "face: %zu vertices, %zu triangles; renderer: %s\n", mesh.mesh.vertexCount(),
               mesh.mesh.triangleCount(), s.renderer->renderer().context().glRenderer().c_str());
  // The first frame settles the skin and compiles llvmpipe's shaders: not a steady frame.
  ShotFrame frame;
  if (Status st = s.renderer->renderFrame(s.next++, &frame); !st) s.error = st.error().message;
  return s;
}

void BM_RenderFrame(benchmark::State& state) {
  static Shot shots[2] = {makeShot(ImageFormat::Png), makeShot(ImageFormat::Exr)};
  Shot& shot = shots[state.range(0)];
  if (!shot.error.empty()) {
    state.SkipWithError(shot.error.c_str());
    return;
  }
  ShotFrame frame;
  ShotFrameTimings sum;
  for (auto _ : state) {
    if (shot.next > 240) shot.next = 2;  // frame 2 after 240: one rewind to the start
    Status st = shot.renderer->renderFrame(shot.next++, &frame);
    if (st) st = shot.renderer->writeFrame(shot.file, &frame);
    if (!st) {
      state.SkipWithError(st.error().message.c_str());
      break;
    }
    sum.evaluation.simulation += frame.timings.evaluation.simulation;
    sum.evaluation.bulge += frame.timings.evaluation.bulge;
    sum.evaluation.normals += frame.timings.evaluation.normals;
    sum.draw += frame.timings.draw;
    sum.readBack += frame.timings.readBack;
    sum.write += frame.timings.write;
  }
  const double n = double(state.iterations());
  const auto ms = [&](double seconds) { return benchmark::Counter(1e3 * seconds / n); };
  state.counters["fps"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["sim_ms"] = ms(sum.evaluation.simulation);
  state.counters["bulge_ms"] = ms(sum.evaluation.bulge);
  state.counters["normals_ms"] = ms(sum.evaluation.normals);
  state.counters["draw_ms"] = ms(sum.draw);
  state.counters["readback_ms"] = ms(sum.readBack);
  state.counters["write_ms"] = ms(sum.write);
  std::filesystem::remove(shot.file);
}
BENCHMARK(BM_RenderFrame)
    ->ArgName("exr")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace
