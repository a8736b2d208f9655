// SpringSolver against a plain edge-scatter symplectic-Euler reference on the same meshes
// (grids of 10k, 40k, 160k vertices, in their own order and shuffled), the model build, and
// one 30 fps animation frame of the default face with its muscles. Counters: ns per spring-step and
// per vertex-step (the ratio to the reference is the quotient of the two benchmarks' figures).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/sim/face_rig.h"
#include "mimic/sim/spring_solver.h"

namespace {

using namespace mimic;

TriMesh gridMesh(int n, bool shuffle) {
  TriMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.positions.push_back({float(i), float(j), 0.1f * std::sin(0.3f * i)});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = j * n + i, b = a + 1, d = a + n, e = d + 1;
      m.triangles.push_back({a, b, e});
      m.triangles.push_back({a, e, d});
    }
  if (shuffle) {
    std::vector<uint32_t> perm(m.positions.size());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(1));
    auto p = m.positions;
    for (size_t i = 0; i < perm.size(); ++i) p[perm[i]] = m.positions[i];
    m.positions = p;
    for (auto& t : m.triangles)
      for (auto& v : t) v = perm[v];
  }
  return m;
}

// Seconds per spring-step and per vertex-step (printed with SI prefixes: "5.1n" = 5.1 ns).
void perStep(benchmark::State& state, size_t springs, size_t vertices) {
  const auto flags = benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert;
  state.counters["spring_step"] = benchmark::Counter(double(springs), flags);
  state.counters["vertex_step"] = benchmark::Counter(double(vertices), flags);
}

int sideFor(int64_t vertices) {
  return int(std::lround(std::sqrt(double(vertices))));
}

// The reference: springs = mesh edges in file order, AoS positions, scatter per edge.
void BM_ReferenceEdgeScatter(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), state.range(1) != 0);
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<float> rest(edges.size());
  std::vector<glm::vec3> x = mesh.positions, v(x.size(), glm::vec3(0.0f)), f(x.size());
  for (size_t s = 0; s < edges.size(); ++s)
    rest[s] = glm::length(x[edges[s].second] - x[edges[s].first]);
  x[0].z += 0.5f;  // something to do
  const float k = 100.0f, dt = 1e-3f, invM = 10.0f;
  for (auto _ : state) {
    std::fill(f.begin(), f.end(), glm::vec3(0.0f));
    for (size_t s = 0; s < edges.size(); ++s) {
      const glm::vec3 d = x[edges[s].second] - x[edges[s].first];
      const float len = glm::length(d);
      const glm::vec3 fs = k * (len - rest[s]) / len * d;
      f[edges[s].first] += fs;
      f[edges[s].second] -= fs;
    }
    for (size_t i = 0; i < x.size(); ++i) {
      v[i] = 0.999f * (v[i] + dt * invM * f[i]);
      x[i] += dt * v[i];
    }
    benchmark::DoNotOptimize(x.data());
  }
  perStep(state, edges.size(), x.size());
}

void BM_SpringSolverStep(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), state.range(1) != 0);
  SpringModelOptions mo;
  mo.bendStiffness = state.range(2) ? mo.bendStiffness : 0.0f;
  SpringModel model = *buildSpringModel(mesh, mo);
  if (!state.range(2)) {  // edges only, the same springs as the reference
    SpringModel edgesOnly = model;
    size_t w = 0;
    for (size_t s = 0; s < model.springCount(); ++s) {
      if (model.stiffness[s] == 0.0f) continue;
      edgesOnly.springA[w] = model.springA[s];
      edgesOnly.springB[w] = model.springB[s];
      edgesOnly.stiffness[w] = model.stiffness[s];
      edgesOnly.restLength[w] = model.restLength[s];
      ++w;
    }
    for (auto* v : {&edgesOnly.springA, &edgesOnly.springB}) v->resize(w);
    edgesOnly.stiffness.resize(w);
    edgesOnly.restLength.resize(w);
    model = std::move(edgesOnly);
  }
  const size_t springs = model.springCount(), vertices = model.vertexCount();
  SpringSolver solver(std::move(model), {});
  auto p = solver.positions();
  p[0].z += 0.5f;
  (void)solver.setPositions(p);
  const float dt = solver.stableTimeStep();
  for (auto _ : state) solver.step(dt);
  perStep(state, springs, vertices);
}

void BM_BuildSpringModel(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), true);
  for (auto _ : state) benchmark::DoNotOptimize(buildSpringModel(mesh));
}

// One 30 fps animation frame of the default face as the viewer runs it: the muscles' forces for
// the frame's amplitudes (an expression that changes every frame, so the sparse force sum is
// paid each time), then every substep that stability needs.
void BM_DefaultFaceFrame30fps(benchmark::State& state) {
  FaceRig rig = *FaceRig::create(referenceMask());
  const std::vector<double> target = *rig.muscles().expressionAmplitudes("happiness_2");
  std::vector<double> amps(target.size());
  int substeps = 0, frame = 0;
  for (auto _ : state) {
    const double ramp = 0.5 + 0.5 * std::sin(0.1 * frame++);
    for (size_t i = 0; i < amps.size(); ++i) amps[i] = ramp * target[i];
    (void)rig.setAmplitudes(amps);
    substeps = rig.advance(1.0f / 30.0f).substeps;
  }
  state.counters["substeps"] = substeps;
  state.counters["vertices"] = double(rig.restMesh().mesh.vertexCount());
  state.counters["springs"] = double(rig.solver().model().springCount());
}

// Args: vertices, shuffled, (solver only) bending springs on.
BENCHMARK(BM_ReferenceEdgeScatter)
    ->ArgsProduct({{10000, 40000, 160000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpringSolverStep)
    ->ArgsProduct({{10000, 40000, 160000}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildSpringModel)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DefaultFaceFrame30fps)->Unit(benchmark::kMillisecond);

}  // namespace
