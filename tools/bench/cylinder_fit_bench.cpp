// Cylinder fit timings: 2k, 20k and 200k points of a 120-degree noisy arc (a face-sized patch,
// r = 80 mm, noise 0.5% of r), started 20 degrees off the axis, both energies; plus the
// automatic start alone and the flattening of the same points.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include "mimic/geometry/cylinder_fit.h"
#include "mimic/geometry/cylindrical_flattening.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<glm::dvec3> arc(int count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, 0.4);
  std::vector<glm::dvec3> pts;
  pts.reserve(count);
  for (int i = 0; i < count; ++i) {
    const double th = uni(rng) * 120.0 * kPi / 180.0, h = uni(rng) * 150.0;
    const double rho = 80.0 + noise(rng);
    pts.emplace_back(rho * std::sin(th), h, rho * std::cos(th));
  }
  return pts;
}

void fit(benchmark::State& state, mimic::CylinderEnergy energy) {
  const std::vector<glm::dvec3> pts = arc(int(state.range(0)));
  const double tilt = 20.0 * kPi / 180.0;
  const mimic::Cylinder start{{5, 0, 5}, {std::sin(tilt), std::cos(tilt), 0.0}, 70.0};
  mimic::CylinderFitOptions options;
  options.energy = energy;
  int iterations = 0;
  for (auto _ : state) {
    auto s = mimic::fitCylinder(pts, start, options);
    if (!s || !s->usable) state.SkipWithError("fit failed");
    iterations = s ? s->iterations : 0;
    benchmark::DoNotOptimize(s);
  }
  state.counters["ceres_iterations"] = iterations;
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_FitCylinderPaper(benchmark::State& state) {
  fit(state, mimic::CylinderEnergy::Paper);
}
void BM_FitCylinderNormalized(benchmark::State& state) {
  fit(state, mimic::CylinderEnergy::Normalized);
}

void BM_InitialCylinder(benchmark::State& state) {
  const std::vector<glm::dvec3> pts = arc(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(mimic::estimateInitialCylinder(pts));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_FlattenPoints(benchmark::State& state) {
  const std::vector<glm::dvec3> pts = arc(int(state.range(0)));
  auto chart = mimic::makeCylinderChartFacing(mimic::Cylinder{{0, 0, 0}, {0, 1, 0}, 80.0}, pts);
  if (!chart) {
    state.SkipWithError("no chart");
    return;
  }
  for (auto _ : state)
    for (const glm::dvec3& p : pts) benchmark::DoNotOptimize(mimic::flattenPoint(*chart, p));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_FitCylinderPaper)->Arg(2000)->Arg(20000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitCylinderNormalized)
    ->Arg(2000)
    ->Arg(20000)
    ->Arg(200000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InitialCylinder)->Arg(2000)->Arg(20000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlattenPoints)->Arg(200000)->Unit(benchmark::kMillisecond);

}  // namespace
