// The whole-face bulge pass of every frame (paper §5.3): WrinkleBulge::apply on the default
// face (reference mask, tessellated: every wrinkle), at rest below AGE0 (the cost of measuring
// the sections), at ages 50 and 70, compressed across the wrinkles (muscles acting), and with
// every section solved rather than interpolated. Each iteration copies the rest positions back
// first (also timed: BM_CopyPositions is that copy alone). Setup (tables, sections) is
// WrinkleBulgeCreate.
#include <vector>

#include <benchmark/benchmark.h>

#include "mimic/bulge/wrinkle_bulge.h"
#include "mimic/mask/mask_io.h"

namespace {

using namespace mimic;

const MaskMesh& face() {
  static const MaskMesh m = tessellateMask(referenceMask()).value();
  return m;
}

const WrinkleBulge& bulge(bool everySection = false) {
  static const WrinkleBulge interpolated = WrinkleBulge::create(face(), referenceMask()).value();
  static const WrinkleBulge every = [] {
    WrinkleBulgeOptions o;
    o.sectionSpacing = 0.0;
    return WrinkleBulge::create(face(), referenceMask(), o).value();
  }();
  return everySection ? every : interpolated;
}

// The face squeezed 8 % toward its middle row by row: every horizontal wrinkle compressed.
std::vector<glm::vec3> squeezed() {
  std::vector<glm::vec3> p = face().mesh.positions;
  for (glm::vec3& q : p) q.y *= 0.92f;
  return p;
}

void runPass(benchmark::State& state, const std::vector<glm::vec3>& input, double age,
             bool everySection) {
  const WrinkleBulge& wb = bulge(everySection);
  std::vector<glm::vec3> p;
  BulgeParams params;
  params.age = age;
  BulgeSummary s;
  for (auto _ : state) {
    p = input;
    s = wb.apply(p, params);
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["sections"] = double(s.sections);
  state.counters["solves"] = double(s.solves);
  state.counters["moved"] = double(s.verticesMoved);
  state.counters["depth_mm"] = s.maxDepth;
}

void BM_FacePassRest30(benchmark::State& state) {
  runPass(state, face().mesh.positions, 30.0, false);
}
void BM_FacePassAge50(benchmark::State& state) {
  runPass(state, face().mesh.positions, 50.0, false);
}
void BM_FacePassAge70(benchmark::State& state) {
  runPass(state, face().mesh.positions, 70.0, false);
}
void BM_FacePassAge70Compressed(benchmark::State& state) {
  static const std::vector<glm::vec3> p = squeezed();
  runPass(state, p, 70.0, false);
}
void BM_FacePassAge70EverySection(benchmark::State& state) {
  runPass(state, face().mesh.positions, 70.0, true);
}

void BM_CopyPositions(benchmark::State& state) {
  std::vector<glm::vec3> p;
  for (auto _ : state) {
    p = face().mesh.positions;
    benchmark::DoNotOptimize(p.data());
  }
}

void BM_WrinkleBulgeCreate(benchmark::State& state) {
  for (auto _ : state) {
    Expected<WrinkleBulge> wb = WrinkleBulge::create(face(), referenceMask());
    benchmark::DoNotOptimize(wb.ok());
  }
}

BENCHMARK(BM_FacePassRest30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FacePassAge50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FacePassAge70)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FacePassAge70Compressed)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FacePassAge70EverySection)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CopyPositions)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WrinkleBulgeCreate)->Unit(benchmark::kMillisecond);

}  // namespace
