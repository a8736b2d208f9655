// The tabulated S (eq. 14): grid layout, exactness at nodes, multilinearity, clamping and
// scaling outside the box, option validation, and the monotonicity the inverse relies on.
#include "mimic/bulge/arc_length_table.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace mimic {
namespace {

constexpr double kPi = std::numbers::pi;

const ArcLengthTable& paper2D() {
  static const ArcLengthTable t = ArcLengthTable::build(ArcLengthTable::Options::paper2D()).value();
  return t;
}
const ArcLengthTable& paper3D() {
  static const ArcLengthTable t = ArcLengthTable::build(ArcLengthTable::Options::paper3D()).value();
  return t;
}

TEST(ArcLengthTable, PaperGridsHaveThePapersNodes) {
  const ArcLengthTable& t2 = paper2D();
  EXPECT_EQ(t2.dCount(), 21);
  EXPECT_EQ(t2.aCount(), 11);
  EXPECT_EQ(t2.alphaCount(), 11);
  EXPECT_DOUBLE_EQ(t2.dAt(20), 20.1);
  EXPECT_DOUBLE_EQ(t2.aAt(10), 10.0);
  EXPECT_NEAR(t2.alphaAt(10), kPi / 2, 1e-15);
  EXPECT_EQ(t2.buildSummary().nodes, 21u * 11u * 11u);
  EXPECT_EQ(t2.buildSummary().bytes, 21u * 11u * 11u * sizeof(float));
  const ArcLengthTable& t3 = paper3D();
  EXPECT_EQ(t3.alphaCount(), 21);
  EXPECT_NEAR(t3.alphaAt(20), kPi, 1e-15);
  EXPECT_EQ(t3.buildSummary().bytes, 4851u * sizeof(float));
  EXPECT_GT(t3.buildSummary().seconds, 0.0);
  EXPECT_GT(t3.buildSummary().quadratureIntervals, int(4851));
  EXPECT_DOUBLE_EQ(t3.maxAmplitudeRatio(), 100.0);
  std::printf("paper 2D table: %zu nodes, %zu bytes, built in %.2f ms\n", t2.buildSummary().nodes,
              t2.buildSummary().bytes, 1e3 * t2.buildSummary().seconds);
  std::printf("paper 3D table: %zu nodes, %zu bytes, built in %.2f ms\n", t3.buildSummary().nodes,
              t3.buildSummary().bytes, 1e3 * t3.buildSummary().seconds);
}

// Polyline through 4001 points of the segment: independent of the quadrature.
double polylineLength(const BulgeSegment& s) {
  double length = 0.0;
  glm::dvec2 prev{0.0, 0.0};
  for (int i = 1; i <= 4000; ++i) {
    const glm::dvec2 p = bulgePoint(s, i / 4000.0);
    length += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  return length;
}

TEST(ArcLengthTable, NodesHoldTheArcLength) {
  const ArcLengthTable& t = paper3D();
  for (int i = 0; i < t.dCount(); i += 4)
    for (int j = 0; j < t.aCount(); j += 3)
      for (int k = 0; k < t.alphaCount(); k += 5) {
        const BulgeSegment s{t.dAt(i), t.aAt(j), t.alphaAt(k)};
        EXPECT_NEAR(t.node(i, j, k), polylineLength(s), 1e-5 * t.node(i, j, k))
            << i << " " << j << " " << k;
      }
  // Every node against the adaptive quadrature, to float rounding.
  for (int i = 0; i < t.dCount(); ++i)
    for (int j = 0; j < t.aCount(); ++j)
      for (int k = 0; k < t.alphaCount(); ++k) {
        const double exact = bulgeArcLength(t.dAt(i), t.aAt(j), std::min(t.alphaAt(k), kPi));
        ASSERT_NEAR(t.node(i, j, k), exact, 1e-7 * exact);
      }
}

TEST(ArcLengthTable, LookupIsExactAtNodes) {
  const ArcLengthTable& t = paper3D();
  for (int i = 0; i < t.dCount(); ++i)
    for (int j = 0; j < t.aCount(); ++j)
      for (int k = 0; k < t.alphaCount(); ++k) {
        const double v = t.node(i, j, k);
        ASSERT_NEAR(t.lookup(t.dAt(i), t.aAt(j), t.alphaAt(k)), v, 1e-12 * v)
            << i << " " << j << " " << k;
      }
}

TEST(ArcLengthTable, LookupIsLinearAlongEdges) {
  const ArcLengthTable& t = paper2D();
  for (double f : {0.1, 0.25, 0.5, 0.9}) {
    const int i = 3, j = 4, k = 6;
    const double d0 = t.node(i, j, k);
    EXPECT_NEAR(t.lookup(t.dAt(i) + f * 1.0, t.aAt(j), t.alphaAt(k)),
                (1 - f) * d0 + f * t.node(i + 1, j, k), 1e-12 * d0);
    EXPECT_NEAR(t.lookup(t.dAt(i), t.aAt(j) + f * 1.0, t.alphaAt(k)),
                (1 - f) * d0 + f * t.node(i, j + 1, k), 1e-12 * d0);
    EXPECT_NEAR(t.lookup(t.dAt(i), t.aAt(j), t.alphaAt(k) + f * kPi / 20),
                (1 - f) * d0 + f * t.node(i, j, k + 1), 1e-12 * d0);
  }
}

TEST(ArcLengthTable, LookupIsEquation14InsideACell) {
  const ArcLengthTable& t = paper3D();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const double d = 0.1 + 20.0 * unit(rng), a = 10.0 * unit(rng), alpha = kPi * unit(rng);
    const int i = std::min(int((d - 0.1) / 1.0), 19), j = std::min(int(a), 9),
              k = std::min(int(alpha / (kPi / 20)), 19);
    // Local coordinates in the cube, as in the paper's figure 9.
    const double x = d - t.dAt(i), y = a - t.aAt(j), z = (alpha - t.alphaAt(k)) / (kPi / 20);
    double sum = 0.0;
    for (int di = 0; di < 2; ++di)
      for (int dj = 0; dj < 2; ++dj)
        for (int dk = 0; dk < 2; ++dk)
          sum += t.node(i + di, j + dj, k + dk) * (di ? x : 1 - x) * (dj ? y : 1 - y) *
                 (dk ? z : 1 - z);
    ASSERT_NEAR(t.lookup(d, a, alpha), sum, 1e-11 * sum);
  }
}

TEST(ArcLengthTable, InterpolationErrorOfThePaperGrid) {
  // Measured, not just printed: coarse where a/d is large (small d), fine for wide wrinkles.
  const ArcLengthTable& t = paper2D();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0, worstWide = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const double d = 0.1 + 20.0 * unit(rng), a = 10.0 * unit(rng), alpha = kPi / 2 * unit(rng);
    const double exact = bulgeArcLength(d, a, alpha);
    const double err = std::abs(t.lookup(d, a, alpha) - exact) / exact;
    worst = std::max(worst, err);
    if (d >= 5.1) worstWide = std::max(worstWide, err);
  }
  std::printf("paper 2D grid, forward lookup: worst relative error %.3g (d >= 5.1: %.3g)\n", worst,
              worstWide);
  EXPECT_LT(worstWide, 0.01);
  EXPECT_GT(worst, 0.1);  // why the inverse solver polishes on the exact S by default
}

TEST(ArcLengthTable, LookupClampsToTheBoxAndRejectsNaN) {
  const ArcLengthTable& t = paper2D();
  EXPECT_DOUBLE_EQ(t.lookup(0.01, 3.0, 1.0), t.lookup(0.1, 3.0, 1.0));
  EXPECT_DOUBLE_EQ(t.lookup(50.0, 3.0, 1.0), t.lookup(20.1, 3.0, 1.0));
  EXPECT_DOUBLE_EQ(t.lookup(5.0, 30.0, 1.0), t.lookup(5.0, 10.0, 1.0));
  EXPECT_DOUBLE_EQ(t.lookup(5.0, -1.0, 1.0), t.lookup(5.0, 0.0, 1.0));
  EXPECT_DOUBLE_EQ(t.lookup(5.0, 3.0, 2.5), t.lookup(5.0, 3.0, kPi / 2));
  EXPECT_TRUE(std::isnan(t.lookup(std::nan(""), 3.0, 1.0)));
  EXPECT_TRUE(std::isnan(t.lookup(5.0, INFINITY, 1.0)));
  EXPECT_TRUE(std::isnan(t.lookup(5.0, 3.0, -INFINITY)));
}

TEST(ArcLengthTable, ScaledLookupUsesHomogeneity) {
  const ArcLengthTable& t = paper2D();
  // Inside the box: the plain lookup.
  ArcLengthTable::ScaledLookup in = t.lookupScaled(7.3, 4.2, 0.9);
  EXPECT_EQ(in.scale, 1.0);
  EXPECT_FALSE(in.clamped);
  EXPECT_EQ(in.length, t.lookup(7.3, 4.2, 0.9));
  // d beyond the box: S(d, a, α) = k·S(d/k, a/k, α), read where the table holds it.
  ArcLengthTable::ScaledLookup wide = t.lookupScaled(80.4, 20.0, 1.1);
  EXPECT_DOUBLE_EQ(wide.scale, 4.0);
  EXPECT_NEAR(wide.length, 4.0 * t.lookup(20.1, 5.0, 1.1), 1e-12 * wide.length);
  const double exactWide = bulgeArcLength(80.4, 20.0, 1.1);
  EXPECT_NEAR(wide.length, exactWide, 0.01 * exactWide);
  // d below the box, a beyond it.
  ArcLengthTable::ScaledLookup small = t.lookupScaled(0.05, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(small.scale, 0.5);
  EXPECT_NEAR(small.length, 0.5 * t.lookup(0.1, 2.0, 1.0), 1e-12);
  ArcLengthTable::ScaledLookup longA = t.lookupScaled(10.0, 40.0, 1.0);
  EXPECT_DOUBLE_EQ(longA.scale, 4.0);
  EXPECT_FALSE(longA.clamped);
  // a/d beyond aMax/dMin cannot be reached: clamped, still a number.
  ArcLengthTable::ScaledLookup far = t.lookupScaled(1.0, 500.0, 1.0);
  EXPECT_TRUE(far.clamped);
  EXPECT_NEAR(far.length, 10.0 * t.lookup(0.1, 10.0, 1.0), 1e-9);
  EXPECT_TRUE(t.lookupScaled(5.0, 1.0, 2.0).clamped);  // α beyond the 2D table
  EXPECT_TRUE(std::isnan(t.lookupScaled(-1.0, 1.0, 1.0).length));
  EXPECT_TRUE(std::isnan(t.lookupScaled(1.0, -1.0, 1.0).length));
  EXPECT_TRUE(std::isnan(t.lookupScaled(1.0, std::nan(""), 1.0).length));
}

TEST(ArcLengthTable, AlphaSliceIsTheLookupAtFixedDAndA) {
  const ArcLengthTable& t = paper3D();
  const ArcLengthTable::AlphaSlice s = t.alphaSlice(6.4, 2.7);
  for (int k = 0; k < t.alphaCount(); ++k)
    EXPECT_NEAR(s.atNode(k), t.lookup(6.4, 2.7, t.alphaAt(k)), 1e-12 * s.atNode(k));
  for (double alpha : {0.0, 0.33, 1.7, 3.0, kPi})
    EXPECT_NEAR(s.at(alpha), t.lookup(6.4, 2.7, alpha), 1e-12 * s.at(alpha));
}

TEST(ArcLengthTable, MonotonicityOfS) {
  // In α on [0, π/2]: nondecreasing while a/d stays below about 46 ...
  for (double ratio : {0.05, 0.3, 1.0, 3.0, 10.0, 45.0}) {
    double prev = bulgeArcLength(1.0, ratio, 0.0);
    for (int k = 1; k <= 400; ++k) {
      const double v = bulgeArcLength(1.0, ratio, kPi / 2 * k / 400);
      ASSERT_GE(v, prev - 1e-13) << "a/d " << ratio << " step " << k;
      prev = v;
    }
  }
  // ... but not beyond (a tiny dip before α = π/2), and not past ≈ 0.65π in the 3D range.
  EXPECT_LT(bulgeArcLength(1.0, 100.0, kPi / 2), bulgeArcLength(1.0, 100.0, 0.4 * kPi));
  for (double ratio : {0.1, 1.0, 3.0})
    EXPECT_LT(bulgeArcLength(1.0, ratio, kPi), bulgeArcLength(1.0, ratio, 0.65 * kPi));
  // In a at fixed α, everywhere we looked: the amplitude branch of the inverse relies on it.
  for (double alpha : {0.0, 0.2, kPi / 4, kPi / 2, 0.75 * kPi, kPi}) {
    double prev = bulgeArcLength(1.0, 0.0, alpha);
    for (double ratio = 0.05; ratio <= 100.0; ratio += 0.05) {
      const double v = bulgeArcLength(1.0, ratio, alpha);
      ASSERT_GE(v, prev - 1e-13) << "alpha " << alpha << " a/d " << ratio;
      prev = v;
    }
  }
  // The tabulated α profiles inherit it where S is monotone.
  const ArcLengthTable& t = paper2D();
  for (int i = 0; i < t.dCount(); ++i)
    for (int j = 0; j < t.aCount(); ++j) {
      if (t.aAt(j) / t.dAt(i) > 45.0) continue;
      for (int k = 1; k < t.alphaCount(); ++k)
        ASSERT_GE(t.node(i, j, k), t.node(i, j, k - 1)) << i << " " << j << " " << k;
    }
}

TEST(ArcLengthTable, AsymmetricTableTabulatesTheFold) {
  const ArcLengthTable fold = ArcLengthTable::build(ArcLengthTable::Options::asymmetric()).value();
  EXPECT_EQ(fold.options().asymmetry.amplitudeRatio, 1.5);
  EXPECT_EQ(fold.alphaCount(), 21);
  const ArcLengthTable& sym = paper3D();
  int different = 0;
  for (int i = 0; i < fold.dCount(); i += 5)
    for (int j = 1; j < fold.aCount(); j += 3)
      for (int k = 1; k < fold.alphaCount(); k += 4) {
        const BulgeSegment s{fold.dAt(i), fold.aAt(j), fold.alphaAt(k),
                             BulgeAsymmetry::nasolabial()};
        const double exact = bulgeArcLengthAdaptive(s).length;
        EXPECT_NEAR(fold.node(i, j, k), exact, 1e-7 * exact);
        if (std::abs(fold.node(i, j, k) - sym.node(i, j, k)) > 1e-3 * exact) ++different;
      }
  EXPECT_GT(different, 50);
}

TEST(ArcLengthTable, OptionsAreValidated) {
  auto expectRejected = [](ArcLengthTable::Options o, const char* field) {
    std::string error;
    EXPECT_FALSE(o.validate(&error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << error;
    Expected<ArcLengthTable> t = ArcLengthTable::build(o);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find(field), std::string::npos) << t.error().message;
  };
  using O = ArcLengthTable::Options;
  O o;
  o.dStep = 0.3;  // 20 / 0.3 is not whole
  expectRejected(o, "dStep");
  o = {};
  o.dMin = 0.0;
  expectRejected(o, "dMin");
  o = {};
  o.dMax = 0.05;
  expectRejected(o, "dMax");
  o = {};
  o.aStep = -1.0;
  expectRejected(o, "aStep");
  o = {};
  o.aMax = std::nan("");
  expectRejected(o, "aMax");
  o = {};
  o.alphaMax = 4.0;
  expectRejected(o, "alphaMax");
  o = {};
  o.alphaStep = 0.2;
  expectRejected(o, "alphaStep");
  o = O::paper3D();
  o.asymmetry = {1.0, 1.5};  // the end angle would pass π
  expectRejected(o, "angleRatio");
  o = {};
  o.asymmetry = {-1.0, 1.0};
  expectRejected(o, "amplitudeRatio");
  o = {};
  o.dStep = 0.001;
  o.aStep = 0.001;
  expectRejected(o, "maxNodes");
  o = {};
  o.quadratureTolerance = 0.0;
  expectRejected(o, "quadratureTolerance");
  // A finer grid is just a parameter.
  O fine;
  fine.dStep = 0.5;
  fine.aStep = 0.5;
  fine.alphaStep = kPi / 40;
  std::string error;
  EXPECT_TRUE(fine.validate(&error)) << error;
  const ArcLengthTable t = ArcLengthTable::build(fine).value();
  EXPECT_EQ(t.dCount(), 41);
  EXPECT_EQ(t.aCount(), 21);
  EXPECT_EQ(t.alphaCount(), 21);
}

}  // namespace
}  // namespace mimic
