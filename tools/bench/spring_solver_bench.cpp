// SpringSolver against a plain edge-scatter symplectic-Euler reference on the same meshes
// (grids of 10k, 40k, 160k vertices, in their own order and shuffled), the model build, and
// one 30 fps animation frame of the default face with its muscles.
//
// BM_ReferenceEdgeScatter: the reference alone (springs = edges, the mesh's own order).
// BM_SpringSolverStep: the solver's step() (or step(dt, 4): four steps fused in one pass), with the
// reference stepped as many times on the same mesh and the
// same springs in the same iterations, each timed on this thread's CPU clock, so the ratio
// (reference / solver) is measured under the same machine load: on a shared machine it is the
// robust figure. Counters in ns: spring_step_ns, vertex_step_ns (the solver), ref_spring_step_ns,
// ratio_to_reference, and vs_blender = 400 ns / vertex_step_ns, where 400 ns per vertex-step is
// the figure for Blender 3.4's soft body (goal springs, 10 steps per frame; not run
// here).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <numeric>
#include <random>
#include <string>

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

double threadSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

std::vector<std::pair<uint32_t, uint32_t>> meshEdges(const TriMesh& mesh) {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

// The reference: AoS positions in the mesh's order, springs sorted by (a, b), one scatter per
// spring, then symplectic Euler with a constant decay.
struct Reference {
  std::vector<std::pair<uint32_t, uint32_t>> springs;
  std::vector<float> rest;
  std::vector<glm::vec3> x, v, f;

  Reference(const TriMesh& mesh, std::vector<std::pair<uint32_t, uint32_t>> s)
      : springs(std::move(s)), x(mesh.positions), v(x.size(), glm::vec3(0.0f)), f(x.size()) {
    rest.resize(springs.size());
    for (size_t i = 0; i < springs.size(); ++i)
      rest[i] = glm::length(x[springs[i].second] - x[springs[i].first]);
    x[0].z += 0.5f;  // something to do
  }
  void step() {
    const float k = 100.0f, dt = 1e-3f, invM = 10.0f;
    std::fill(f.begin(), f.end(), glm::vec3(0.0f));
    for (size_t s = 0; s < springs.size(); ++s) {
      const glm::vec3 d = x[springs[s].second] - x[springs[s].first];
      const float len = glm::length(d);
      const glm::vec3 fs = k * (len - rest[s]) / len * d;
      f[springs[s].first] += fs;
      f[springs[s].second] -= fs;
    }
    for (size_t i = 0; i < x.size(); ++i) {
      v[i] = 0.999f * (v[i] + dt * invM * f[i]);
      x[i] += dt * v[i];
    }
    benchmark::DoNotOptimize(x.data());
  }
};

void BM_ReferenceEdgeScatter(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), state.range(1) != 0);
  Reference ref(mesh, meshEdges(mesh));
  for (auto _ : state) ref.step();
  perStep(state, ref.springs.size(), ref.x.size());
}

// MIMIC_SPRING_KERNEL=portable|avx2|avx512 compares the kernels (default: the widest).
SpringSolverOptions solverOptions() {
  SpringSolverOptions o;
  const char* k = std::getenv("MIMIC_SPRING_KERNEL");
  for (SimdKernel c : {SimdKernel::kPortable, SimdKernel::kAvx2, SimdKernel::kAvx512})
    if (k && std::string(k) == simdKernelName(c)) o.kernel = c;
  return o;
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
  // The reference on the same springs, in mesh vertex numbers and sorted like its edges.
  std::vector<std::pair<uint32_t, uint32_t>> same(springs);
  for (size_t s = 0; s < springs; ++s) {
    const uint32_t a = model.order[model.springA[s]], b = model.order[model.springB[s]];
    same[s] = {std::min(a, b), std::max(a, b)};
  }
  std::sort(same.begin(), same.end());
  Reference ref(mesh, std::move(same));
  SpringSolver solver(std::move(model), solverOptions());
  auto p = solver.positions();
  p[0].z += 0.5f;
  (void)solver.setPositions(p);
  const float dt = solver.stableTimeStep();
  const int fused = int(state.range(3));
  double ours = 0.0, theirs = 0.0;
  for (auto _ : state) {
    const double t0 = threadSeconds();
    if (fused == 1)
      solver.step(dt);
    else
      solver.step(dt, fused);
    const double t1 = threadSeconds();
    for (int k = 0; k < fused; ++k) ref.step();
    const double t2 = threadSeconds();
    ours += t1 - t0;
    theirs += t2 - t1;
    state.SetIterationTime(t1 - t0);
  }
  const double steps = double(state.iterations()) * fused;
  const double perSpring = 1e9 * ours / steps / double(springs);
  const double perVertex = 1e9 * ours / steps / double(vertices);
  state.counters["spring_step_ns"] = perSpring;
  state.counters["vertex_step_ns"] = perVertex;
  state.counters["ref_spring_step_ns"] = 1e9 * theirs / steps / double(springs);
  state.counters["ratio_to_reference"] = theirs / ours;
  state.counters["vs_blender"] = 400.0 / perVertex;
  state.SetLabel(simdKernelName(solver.kernel()));
}

// Wall time of six substeps (a 30 fps frame of the face) with 1 or 2 threads on the 40k grid
// with bending springs: the second thread counts only if the 2-thread row is 1.6x faster.
void BM_SpringSolverThreads(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), false);
  SpringSolverOptions so = solverOptions();
  so.threads = int(state.range(1));
  SpringSolver solver(*buildSpringModel(mesh), so);
  auto p = solver.positions();
  p[0].z += 0.5f;
  (void)solver.setPositions(p);
  const float dt = solver.stableTimeStep();
  for (auto _ : state) solver.step(dt, 6);
  perStep(state, 6 * solver.model().springCount(), 6 * solver.model().vertexCount());
  state.SetLabel(simdKernelName(solver.kernel()));
}

void BM_BuildSpringModel(benchmark::State& state) {
  const TriMesh mesh = gridMesh(sideFor(state.range(0)), true);
  for (auto _ : state) benchmark::DoNotOptimize(buildSpringModel(mesh));
}

// One 30 fps animation frame of the default face as the viewer runs it: the muscles' forces for
// the frame's amplitudes (an expression that changes every frame, so the sparse force sum is
// paid each time), then every substep that stability needs, under `target` amplitudes ramped
// between `low` and 1. Args: the lips' contact (1, the default) or none (0), the lip hinges'
// rings (FaceRigOptions::lipHingeRings; 1 is the default) and the groove's hinge rows below the
// mentolabial wrinkle (FaceRigOptions::grooveHingeRows; 4 is the default, 0 none; /0/0 is the
// skin without hinges).
void faceFrames(benchmark::State& state, const std::vector<double>& target, double low) {
  FaceRigOptions o;
  if (state.range(0) == 0) o.lipContactRows = 0;
  o.lipHingeRings = int(state.range(1));
  o.grooveHingeRows = int(state.range(2));
  FaceRig rig = *FaceRig::create(referenceMask(), o);
  std::vector<double> amps(target.size());
  int substeps = 0, frame = 0;
  double pushing = 0.0;
  for (auto _ : state) {
    const double ramp = low + (1.0 - low) * (0.5 + 0.5 * std::sin(0.1 * frame++));
    for (size_t i = 0; i < amps.size(); ++i) amps[i] = ramp * target[i];
    (void)rig.setAmplitudes(amps);
    substeps = rig.advance(1.0f / 30.0f).substeps;
    pushing += double(rig.solver().contactsPushing());
  }
  state.counters["substeps"] = substeps;
  state.counters["vertices"] = double(rig.restMesh().mesh.vertexCount());
  state.counters["springs"] = double(rig.solver().model().springCount());
  state.counters["contact_triangles"] =
      double(rig.solver().model().contactFirst.size() + rig.solver().model().contactSecond.size());
  state.counters["pushing_per_frame"] = frame > 0 ? pushing / frame : 0.0;
  state.counters["hinges"] = double(rig.solver().model().hingeCount());
}

void BM_DefaultFaceFrame30fps(benchmark::State& state) {
  const FaceRig rig = *FaceRig::create(referenceMask());
  faceFrames(state, *rig.muscles().expressionAmplitudes("happiness_2"), 0.0);
}

// The lips pressed into each other: the pucker between amplitude 1 and 2 (without contact they
// pass through each other from 1.5 on).
void BM_LipsPressedFrame30fps(benchmark::State& state) {
  const FaceRig rig = *FaceRig::create(referenceMask());
  std::vector<double> target(rig.muscles().actionCount(), 0.0);
  target[*rig.muscles().find("orbicularis_oris_pucker")] = kMaxActionAmplitude;
  faceFrames(state, target, 0.5);
}

// Args: vertices, shuffled, (solver only) bending springs on, steps per call (1: step(dt);
// 4: step(dt, 4), four steps in one pass over memory, as advance() runs a frame's substeps).
BENCHMARK(BM_ReferenceEdgeScatter)
    ->ArgsProduct({{10000, 40000, 160000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpringSolverStep)
    ->ArgsProduct({{10000, 40000, 160000}, {0, 1}, {0, 1}, {1, 4}})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpringSolverThreads)
    ->ArgsProduct({{40000, 160000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildSpringModel)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DefaultFaceFrame30fps)
    ->Args({1, 1, 4})
    ->Args({0, 1, 4})
    ->Args({1, 1, 0})
    ->Args({1, 0, 0})
    ->Args({0, 0, 0})
    ->Args({1, 2, 4})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LipsPressedFrame30fps)
    ->Args({1, 1, 4})
    ->Args({0, 1, 4})
    ->Unit(benchmark::kMillisecond);

}  // namespace
