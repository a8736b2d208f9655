// The cost of placing the mouth's cavity (mask/mouth_cavity.h) for a posed skin, which `mimic
// render`, the viewer and `bake` pay every frame: two rigid (Kabsch) fits over the lips' rows
// and one position per cavity vertex; and of its normals, which the renderer needs too. On
// the default face (407 cavity vertices; three rows of each lip between the corners), posed by
// jaw_open at 1 so the fits have real motion to find.
//   build/tools/bench/mouth_cavity_bench
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/sim/face_rig.h"

namespace {

using namespace mimic;

struct Posed {
  MaskMesh rest;
  MouthCavity cavity;
  std::vector<glm::vec3> skin;
};

const Posed& posed() {
  static const Posed p = [] {
    FaceRig rig = *FaceRig::create(referenceMask());
    if (!rig.setAmplitude("jaw_open", 1.0).ok()) std::abort();
    rig.settle();
    Posed out{rig.restMesh(), *MouthCavity::create(rig.restMesh()), rig.positions()};
    return out;
  }();
  return p;
}

void BM_Place(benchmark::State& state) {
  const Posed& p = posed();
  std::vector<glm::vec3> own;
  for (auto _ : state) {
    p.cavity.place(p.skin, &own);
    benchmark::DoNotOptimize(own.data());
  }
  state.counters["cavity_vertices"] = double(p.cavity.vertexCount());
}
BENCHMARK(BM_Place)->Unit(benchmark::kMicrosecond);

void BM_PlaceAndNormals(benchmark::State& state) {
  const Posed& p = posed();
  std::vector<glm::vec3> own, all = p.skin;
  for (auto _ : state) {
    p.cavity.place(p.skin, &own);
    all.resize(p.skin.size());
    all.insert(all.end(), own.begin(), own.end());
    std::vector<glm::vec3> normals = p.cavity.normals(all);
    benchmark::DoNotOptimize(normals.data());
  }
}
BENCHMARK(BM_PlaceAndNormals)->Unit(benchmark::kMicrosecond);

}  // namespace
