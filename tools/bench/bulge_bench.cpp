// What the bulge tables buy: ns per trilinear lookup, per inverse solve (table only and
// polished on the exact S), per direct arc length (16-point and adaptive Gauss–Legendre), and
// the one-off table builds. Queries cycle through 4096 random points of the paper's box so the
// compiler cannot hoist anything.
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mimic/bulge/arc_length_table.h"
#include "mimic/bulge/bulge_solver.h"
#include "mimic/bulge/segment.h"

namespace {

using namespace mimic;
constexpr double kPi = std::numbers::pi;
constexpr size_t kQueries = 4096;

const ArcLengthTable& table3D() {
  static const ArcLengthTable t = ArcLengthTable::build(ArcLengthTable::Options::paper3D()).value();
  return t;
}

std::vector<BulgeSegment> randomSegments(double alphaMax, BulgeAsymmetry asymmetry = {}) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<BulgeSegment> v(kQueries);
  for (BulgeSegment& s : v)
    s = {0.1 + 20.0 * unit(rng), 10.0 * unit(rng), alphaMax * unit(rng), asymmetry};
  return v;
}

std::vector<BulgeQuery> randomQueries() {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<BulgeQuery> v(kQueries);
  for (BulgeQuery& q : v) {
    q.d = 0.1 + 20.0 * unit(rng);
    q.a = 10.0 * unit(rng);
    q.dReal = q.d * (1.0 + 0.3 * unit(rng));  // up to 30 % dilatation
  }
  return v;
}

void BM_TableLookup(benchmark::State& state) {
  const ArcLengthTable& t = table3D();
  const std::vector<BulgeSegment> q = randomSegments(kPi);
  size_t i = 0;
  for (auto _ : state) {
    const BulgeSegment& s = q[i++ & (kQueries - 1)];
    benchmark::DoNotOptimize(t.lookup(s.d, s.a, s.alpha));
  }
}
BENCHMARK(BM_TableLookup);

void BM_TableLookupScaled(benchmark::State& state) {
  const ArcLengthTable& t = table3D();
  const std::vector<BulgeSegment> q = randomSegments(kPi);
  size_t i = 0;
  for (auto _ : state) {
    const BulgeSegment& s = q[i++ & (kQueries - 1)];
    benchmark::DoNotOptimize(t.lookupScaled(4.0 * s.d, s.a, s.alpha));
  }
}
BENCHMARK(BM_TableLookupScaled);

void BM_Gauss16(benchmark::State& state) {
  const std::vector<BulgeSegment> q = randomSegments(kPi);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(bulgeArcLengthGauss16(q[i++ & (kQueries - 1)]));
}
BENCHMARK(BM_Gauss16);

void BM_Gauss16Asymmetric(benchmark::State& state) {
  const std::vector<BulgeSegment> q = randomSegments(kPi / 2, BulgeAsymmetry::nasolabial());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(bulgeArcLengthGauss16(q[i++ & (kQueries - 1)]));
}
BENCHMARK(BM_Gauss16Asymmetric);

void BM_AdaptiveReference(benchmark::State& state) {
  const std::vector<BulgeSegment> q = randomSegments(kPi);
  AdaptiveArcLengthOptions o;
  o.relativeTolerance = state.range(0) == 0 ? 1e-12 : 1e-8;
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(bulgeArcLengthAdaptive(q[i++ & (kQueries - 1)], o).length);
}
BENCHMARK(BM_AdaptiveReference)->Arg(0)->Arg(1);  // 0: tolerance 1e-12, 1: 1e-8 (polish)

void BM_SolveTableOnly(benchmark::State& state) {
  const ArcLengthTable& t = table3D();
  const std::vector<BulgeQuery> q = randomQueries();
  BulgeSolverOptions o;
  o.polish = false;
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(solveBulge(t, q[i++ & (kQueries - 1)], o).alpha);
}
BENCHMARK(BM_SolveTableOnly);

void BM_SolvePolished(benchmark::State& state) {
  const ArcLengthTable& t = table3D();
  const std::vector<BulgeQuery> q = randomQueries();
  size_t i = 0;
  long evaluations = 0;
  for (auto _ : state) {
    const BulgeSolution s = solveBulge(t, q[i++ & (kQueries - 1)]);
    evaluations += s.evaluations;
    benchmark::DoNotOptimize(s.alpha);
  }
  state.counters["exact_evals"] =
      benchmark::Counter(double(evaluations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SolvePolished);

void BM_TableBuild(benchmark::State& state) {
  const ArcLengthTable::Options o =
      state.range(0) == 2 ? ArcLengthTable::Options::paper2D() : ArcLengthTable::Options::paper3D();
  for (auto _ : state) benchmark::DoNotOptimize(ArcLengthTable::build(o).ok());
}
BENCHMARK(BM_TableBuild)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
