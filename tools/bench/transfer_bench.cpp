// Mask transfer (transferMask, paper section 3.2) onto a ~13,000-vertex face that is not the
// default one: the reference surface with swollen cheeks, re-meshed irregularly at another
// density (130 x 100 jittered samples, random diagonals), made 1.15 x wider, 0.95 x as tall,
// 1.2 x deeper, turned and moved (tests/transfer_faces.h). Counters: the report's figures.
#include <benchmark/benchmark.h>

#include "../../tests/transfer_faces.h"
#include "mimic/transfer/mask_transfer.h"

namespace {

using namespace mimic;

void BM_TransferMask(benchmark::State& state) {
  const testing_faces::FaceTransform t = testing_faces::broadTurned();
  testing_faces::IrregularFaceOptions o;
  o.columns = int(state.range(0));
  o.rows = int(state.range(1));
  const TriMesh face = testing_faces::irregularFace(t, o);
  const Landmarks lm = testing_faces::irregularFaceLandmarks(t, o);
  TransferReport report;
  for (auto _ : state) {
    Expected<TransferResult> r = transferMask(referenceMask(), face, lm);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    report = r->report;
    benchmark::DoNotOptimize(r);
  }
  state.counters["vertices"] = double(face.vertexCount());
  state.counters["max_residual_mm"] = report.maxLandmarkResidual;
  state.counters["wrinkle_mean_mm"] = report.meanWrinkleDistance;
  state.counters["wrinkle_max_mm"] = report.maxWrinkleDistance;
  state.counters["ray_fraction"] = report.rayFraction;
  state.counters["relax_steps"] = report.relaxation.iterations;
}
BENCHMARK(BM_TransferMask)->Args({130, 100})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
