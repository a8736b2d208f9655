// Frame cost of the offscreen renderer at 1280x720 for a face-sized mesh (25k vertices, 50k
// triangles): the draw (GPU work, waited for with glFinish) and the read-back to memory
// measured apart, plus a whole animation frame (vertex update + draw + read-back).
// On a CPU-only machine this is Mesa's llvmpipe; LP_NUM_THREADS sets its thread count.
// Time is wall-clock; CPU is the whole process's (llvmpipe's rasteriser threads included), which
// stays meaningful on a loaded machine.
//
//   build-*/tools/bench/render_bench --benchmark_min_time=2

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "mimic/render/offscreen_renderer.h"

namespace {

using namespace mimic;

constexpr int kWidth = 1280, kHeight = 720;

// A UV sphere with horizontal sinusoidal furrows (wrinkle-like relief): 113 x 225 vertices,
// 49,728 triangles.
TriMesh makeFurrowedSphere(float phase) {
  constexpr int kRings = 112, kSegments = 224;
  constexpr float kRadius = 100.0f;
  TriMesh m;
  for (int i = 0; i <= kRings; ++i) {
    const float theta = float(M_PI) * float(i) / kRings;
    const float r = kRadius + 1.5f * std::sin(24.0f * theta + phase);
    for (int j = 0; j <= kSegments; ++j) {
      const float phi = 2.0f * float(M_PI) * float(j) / kSegments;
      m.positions.push_back(r * glm::vec3(std::sin(theta) * std::sin(phi), std::cos(theta),
                                          std::sin(theta) * std::cos(phi)));
    }
  }
  for (int i = 0; i < kRings; ++i)
    for (int j = 0; j < kSegments; ++j) {
      const uint32_t a = uint32_t(i * (kSegments + 1) + j), b = a + kSegments + 1;
      if (i != 0) m.triangles.push_back({a, b, a + 1});
      if (i != kRings - 1) m.triangles.push_back({a + 1, b, b + 1});
    }
  m.normals = computeVertexNormals(m.positions, m.triangles);
  return m;
}

struct Fixture {
  std::unique_ptr<OffscreenRenderer> renderer;
  TriMesh mesh = makeFurrowedSphere(0.0f);
  RenderScene scene;
  std::string error;
};

Fixture& fixture(int samples) {
  static Fixture fixtures[2];
  Fixture& f = fixtures[samples > 1 ? 1 : 0];
  if (!f.renderer && f.error.empty()) {
    RenderOptions options;
    options.samples = samples;
    Expected<std::unique_ptr<OffscreenRenderer>> r =
        OffscreenRenderer::create(kWidth, kHeight, options);
    if (!r) {
      f.error = r.error().message;
      return f;
    }
    f.renderer = std::move(*r);
    std::fprintf(stderr, "renderer: %s, %s, %d samples\n",
                 f.renderer->context().glRenderer().c_str(),
                 f.renderer->context().glVersion().c_str(), f.renderer->samples());
    f.scene.mesh = &f.mesh;
    f.scene.camera = frameBox(boundingBox(f.mesh.positions), float(kWidth) / kHeight);
    Polyline line;
    for (int k = 0; k <= 64; ++k)
      line.points.push_back({-100.0f + 200.0f * k / 64.0f, 20.0f, 103.0f});
    f.scene.lines.push_back(line);
    // The first frames compile llvmpipe's shader variants; keep that out of the timings.
    for (int i = 0; i < 2; ++i)
      if (!f.renderer->render(f.scene, RenderOutputs::all())) f.error = "warm-up render failed";
  }
  return f;
}

void labelTriangles(benchmark::State& state, const Fixture& f) {
  state.counters["triangles"] = double(f.mesh.triangleCount());
  state.counters["vertices"] = double(f.mesh.vertexCount());
}

void BM_Draw(benchmark::State& state) {
  Fixture& f = fixture(int(state.range(0)));
  if (!f.renderer) return state.SkipWithError(f.error.c_str());
  const RenderOutputs outputs{true, false, state.range(1) != 0, state.range(1) != 0};
  for (auto _ : state) {
    if (!f.renderer->draw(f.scene, outputs)) return state.SkipWithError("draw failed");
    f.renderer->finish();
  }
  labelTriangles(state, f);
}
// Args: samples, with the depth + normal pass.
BENCHMARK(BM_Draw)
    ->Args({4, 0})
    ->Args({1, 0})
    ->Args({4, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_ReadBack(benchmark::State& state) {
  Fixture& f = fixture(4);
  if (!f.renderer) return state.SkipWithError(f.error.c_str());
  const bool all = state.range(0) != 0;
  const RenderOutputs outputs = all ? RenderOutputs::all() : RenderOutputs{};
  RenderResult result;
  if (!f.renderer->draw(f.scene, outputs)) return state.SkipWithError("draw failed");
  f.renderer->finish();
  for (auto _ : state)
    if (!f.renderer->readBack(outputs, &result)) return state.SkipWithError("read-back failed");
  state.SetBytesProcessed(int64_t(state.iterations()) *
                          int64_t(result.rgba.size() + 4 * result.linearRgba.size() +
                                  4 * result.depth.size() + 12 * result.normals.size()));
}
// Arg: 0 = 8-bit colour only, 1 = colour, linear colour, depth and normals.
BENCHMARK(BM_ReadBack)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_AnimationFrame(benchmark::State& state) {
  Fixture& f = fixture(4);
  if (!f.renderer) return state.SkipWithError(f.error.c_str());
  const TriMesh frames[2] = {makeFurrowedSphere(0.0f), makeFurrowedSphere(1.0f)};
  RenderScene scene = f.scene;
  RenderResult result;
  size_t frame = 0;
  for (auto _ : state) {
    scene.mesh = &frames[frame++ % 2];  // same topology: only vertex data is uploaded
    if (!f.renderer->render(scene, RenderOutputs{}, &result))
      return state.SkipWithError("render failed");
  }
  labelTriangles(state, f);
}
BENCHMARK(BM_AnimationFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
