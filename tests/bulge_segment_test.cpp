// The bulge cross-section: Hermite convention, arc length S (eq. 13) against independent
// computations, homogeneity, symmetry, the asymmetric fold and the samplers.
#include "mimic/bulge/segment.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace mimic {
namespace {

constexpr double kPi = std::numbers::pi;

// Length of the polyline through n + 1 points of C: an independent (under)estimate of S.
double polylineLength(const BulgeSegment& s, int n) {
  double length = 0.0;
  glm::dvec2 prev = bulgePoint(s, 0.0);
  for (int i = 1; i <= n; ++i) {
    const glm::dvec2 p = bulgePoint(s, double(i) / n);
    length += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  return length;
}

TEST(BulgeSegment, HermiteConventionOfEquations11And12) {
  for (const BulgeSegment s :
       {BulgeSegment{10.0, 4.0, 0.7}, BulgeSegment{2.0, 0.5, 1.5}, BulgeSegment{3.0, 2.0, 2.8}}) {
    const glm::dvec2 p0prime{s.a * std::cos(s.alpha), s.a * std::sin(s.alpha)};
    const glm::dvec2 p1prime{s.d - s.a * std::cos(s.alpha), s.a * std::sin(s.alpha)};
    const glm::dvec2 c0 = bulgePoint(s, 0.0), c1 = bulgePoint(s, 1.0);
    EXPECT_NEAR(c0.x, 0.0, 1e-15);
    EXPECT_NEAR(c0.y, 0.0, 1e-15);
    EXPECT_NEAR(c1.x, s.d, 1e-12);
    EXPECT_NEAR(c1.y, 0.0, 1e-12);
    const glm::dvec2 t0 = bulgeDerivative(s, 0.0), t1 = bulgeDerivative(s, 1.0);
    EXPECT_NEAR(t0.x, p0prime.x, 1e-12);  // C'(0) = P0' − P0
    EXPECT_NEAR(t0.y, p0prime.y, 1e-12);
    EXPECT_NEAR(t1.x, s.d - p1prime.x, 1e-12);  // C'(1) = P1 − P1'
    EXPECT_NEAR(t1.y, 0.0 - p1prime.y, 1e-12);
    // The derivative polynomial agrees with central differences of the point formula.
    for (double u : {0.1, 0.37, 0.5, 0.81}) {
      const double h = 1e-6;
      const glm::dvec2 fd = (bulgePoint(s, u + h) - bulgePoint(s, u - h)) / (2.0 * h);
      const glm::dvec2 dv = bulgeDerivative(s, u);
      EXPECT_NEAR(fd.x, dv.x, 1e-6 * (1.0 + std::abs(dv.x)));
      EXPECT_NEAR(fd.y, dv.y, 1e-6 * (1.0 + std::abs(dv.y)));
    }
    // It bulges toward +y for α in (0, π).
    EXPECT_GT(bulgePoint(s, 0.5).y, 0.0);
  }
}

TEST(BulgeSegment, ClosedFormsOfStraightSegments) {
  for (double d : {0.1, 1.0, 7.5, 20.1}) {
    // a = 0: the chord, whatever α.
    for (double alpha : {0.0, 0.8, kPi / 2, kPi}) {
      EXPECT_NEAR(bulgeArcLength(d, 0.0, alpha), d, 1e-12 * d);
      EXPECT_NEAR(bulgeArcLengthGauss16({d, 0.0, alpha}), d, 1e-12 * d);
    }
    // α = 0, a = d/3 (and any a <= 3d): straight, C'x >= 0, length d.
    for (double a : {d / 3, d, 2.9 * d, 3.0 * d}) {
      EXPECT_NEAR(bulgeArcLength(d, a, 0.0), d, 1e-11 * d) << "a = " << a;
      EXPECT_NEAR(bulgeArcLengthGauss16({d, a, 0.0}), d, 1e-11 * d) << "a = " << a;
    }
  }
  // α = 0, a > 3d: the chord is run forward, back and forward again between the roots u1, u2
  // of C'x = 6(d − a)u(1 − u) + a, so S = d + 2(x(u1) − x(u2)); for d = 1, a = 4 that is 11/9.
  for (double ratio : {4.0, 7.0, 30.0}) {
    const double d = 2.0, a = ratio * d;
    const double w = a / (6.0 * (a - d));
    const double u1 = 0.5 * (1.0 - std::sqrt(1.0 - 4.0 * w)), u2 = 1.0 - u1;
    const BulgeSegment s{d, a, 0.0};
    const double expected = d + 2.0 * (bulgePoint(s, u1).x - bulgePoint(s, u2).x);
    EXPECT_NEAR(bulgeArcLength(d, a, 0.0), expected, 1e-10 * expected) << "a/d = " << ratio;
  }
  EXPECT_NEAR(bulgeArcLength(1.0, 4.0, 0.0), 11.0 / 9.0, 1e-12);
}

TEST(BulgeSegment, AdaptiveMatchesDensePolyline) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 60; ++n) {
    BulgeSegment s{0.1 + 20.0 * unit(rng), 10.0 * unit(rng), kPi * unit(rng)};
    if (n % 3 == 0) s.asymmetry = BulgeAsymmetry::nasolabial();
    const ArcLengthSummary exact = bulgeArcLengthAdaptive(s);
    ASSERT_TRUE(exact.converged);
    const double poly = polylineLength(s, 20000);
    // A polyline is never longer than the curve, and converges to it like 1/n².
    EXPECT_GE(exact.length, poly * (1.0 - 1e-13));
    EXPECT_NEAR(exact.length, poly, 2e-7 * exact.length)
        << "d " << s.d << " a " << s.a << " alpha " << s.alpha;
  }
}

TEST(BulgeSegment, Gauss16AgreesWithAdaptiveOnSmoothSegments) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worstSmooth = 0.0, worstAll = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const BulgeSegment s{0.1 + 20.0 * unit(rng), 10.0 * unit(rng), kPi * unit(rng)};
    const double exact = bulgeArcLength(s.d, s.a, s.alpha);
    const double err = std::abs(bulgeArcLengthGauss16(s) - exact) / exact;
    worstAll = std::max(worstAll, err);
    // α <= π/2 away from the loops (a cos α well below 3d): |C'| is smooth on [0, 1/2].
    if (s.alpha <= kPi / 2 && s.a * std::cos(s.alpha) < 2.5 * s.d)
      worstSmooth = std::max(worstSmooth, err);
  }
  EXPECT_LT(worstSmooth, 1e-5);
  EXPECT_LT(worstAll, 1e-2);  // near-cusp loops: the fixed rule is only approximate
}

TEST(BulgeSegment, HomogeneousOfDegreeOne) {
  for (const BulgeAsymmetry asym : {BulgeAsymmetry{}, BulgeAsymmetry::nasolabial()})
    for (double k : {1e-200, 0.01, 0.5, 3.0, 250.0, 1e200}) {  // no overflow at either end
      const BulgeSegment s{1.7, 2.3, 1.1, asym};
      const BulgeSegment ks{k * s.d, k * s.a, s.alpha, asym};
      const double base = bulgeArcLengthAdaptive(s).length;
      EXPECT_NEAR(bulgeArcLengthAdaptive(ks).length, k * base, 1e-11 * k * base);
      EXPECT_NEAR(bulgeArcLengthGauss16(ks), k * bulgeArcLengthGauss16(s), 1e-12 * k * base);
    }
}

TEST(BulgeSegment, SymmetricAboutTheMedianLine) {
  for (const BulgeSegment s :
       {BulgeSegment{5.0, 3.0, 1.2}, BulgeSegment{1.0, 4.5, 0.3}, BulgeSegment{2.0, 1.0, 2.5}})
    for (double u : {0.0, 0.1, 0.25, 0.4, 0.5}) {
      const glm::dvec2 p = bulgePoint(s, u), q = bulgePoint(s, 1.0 - u);
      EXPECT_NEAR(q.x, s.d - p.x, 1e-12);
      EXPECT_NEAR(q.y, p.y, 1e-12);
      const glm::dvec2 dp = bulgeDerivative(s, u), dq = bulgeDerivative(s, 1.0 - u);
      EXPECT_NEAR(dq.x, dp.x, 1e-12);
      EXPECT_NEAR(dq.y, -dp.y, 1e-12);
    }
}

TEST(BulgeSegment, AsymmetricFoldIsSteepOnOneSideShallowOnTheOther) {
  const BulgeAsymmetry fold = BulgeAsymmetry::nasolabial();
  const BulgeSegment s{10.0, 8.0, 1.3, fold};
  // End tangent as documented: λ·a at angle μ·α.
  const glm::dvec2 t1 = bulgeDerivative(s, 1.0);
  EXPECT_NEAR(std::hypot(t1.x, t1.y), fold.amplitudeRatio * s.a, 1e-12);
  EXPECT_NEAR(std::atan2(-t1.y, t1.x), fold.angleRatio * s.alpha, 1e-12);
  // Not mirror-symmetric: the crest leans toward P0.
  double crestX = 0.0, crestY = -1.0;
  for (int i = 0; i <= 2000; ++i) {
    const glm::dvec2 p = bulgePoint(s, i / 2000.0);
    if (p.y > crestY) crestY = p.y, crestX = p.x;
  }
  EXPECT_LT(crestX, 0.45 * s.d);
  // Heights a quarter of the chord in from each end differ (they would match if mirrored).
  auto heightAt = [&](double x) {
    double bestY = 0.0, bestDx = INFINITY;
    for (int i = 0; i <= 20000; ++i) {
      const glm::dvec2 p = bulgePoint(s, i / 20000.0);
      if (std::abs(p.x - x) < bestDx) bestDx = std::abs(p.x - x), bestY = p.y;
    }
    return bestY;
  };
  EXPECT_GT(heightAt(0.25 * s.d) - heightAt(0.75 * s.d), 0.1 * crestY);
  // Steepest slope rising out of P0 exceeds the steepest coming down into P1.
  EXPECT_GT(std::atan2(bulgeDerivative(s, 0.0).y, bulgeDerivative(s, 0.0).x),
            std::atan2(-t1.y, t1.x) + 0.5);
  // λ = μ = 1 is exactly the symmetric segment.
  const BulgeSegment unit{10.0, 8.0, 1.3, BulgeAsymmetry{1.0, 1.0}};
  EXPECT_EQ(bulgeArcLengthAdaptive(unit).length, bulgeArcLength(10.0, 8.0, 1.3));
  EXPECT_GT(std::abs(bulgeArcLengthAdaptive(s).length - bulgeArcLength(10.0, 8.0, 1.3)), 0.1);
}

TEST(BulgeSegment, AdaptiveReportsConvergenceAndValidatesOptions) {
  const BulgeSegment loop{0.5, 3.0, 0.01};  // a near-cusp loop: refined near the kinks
  const ArcLengthSummary sum = bulgeArcLengthAdaptive(loop);
  EXPECT_TRUE(sum.converged);
  EXPECT_GT(sum.intervals, 10);
  EXPECT_LT(sum.errorEstimate, 1e-9 * sum.length);
  AdaptiveArcLengthOptions shallow;
  shallow.maxDepth = 1;
  EXPECT_FALSE(bulgeArcLengthAdaptive(loop, shallow).converged);
  std::string error;
  AdaptiveArcLengthOptions bad;
  bad.relativeTolerance = 0.0;
  EXPECT_FALSE(bad.validate(&error));
  EXPECT_NE(error.find("relativeTolerance"), std::string::npos);
  bad = {};
  bad.maxDepth = 0;
  EXPECT_FALSE(bad.validate(&error));
  EXPECT_NE(error.find("maxDepth"), std::string::npos);
  bad = {};
  bad.relativeTolerance = 1e-17;  // below rounding
  EXPECT_FALSE(bad.validate(&error));
  bad = {};
  bad.maxIntervals = 0;
  EXPECT_FALSE(bad.validate(&error));
  EXPECT_NE(error.find("maxIntervals"), std::string::npos);
  // A tolerance rounding cannot meet stops at the interval budget instead of recursing
  // 2^maxDepth times, and still returns a good length.
  AdaptiveArcLengthOptions strict;
  strict.relativeTolerance = 1e-15;
  strict.maxIntervals = 200;
  const ArcLengthSummary capped = bulgeArcLengthAdaptive(loop, strict);
  EXPECT_LE(capped.intervals, 210);
  EXPECT_NEAR(capped.length, sum.length, 1e-11 * sum.length);
}

TEST(BulgeSegment, ValidateNamesTheBadField) {
  std::string error;
  EXPECT_TRUE((BulgeSegment{1.0, 2.0, 1.0}).validate(&error));
  EXPECT_FALSE((BulgeSegment{0.0, 2.0, 1.0}).validate(&error));
  EXPECT_NE(error.find("d must"), std::string::npos);
  EXPECT_FALSE((BulgeSegment{std::nan(""), 2.0, 1.0}).validate(&error));
  EXPECT_FALSE((BulgeSegment{1.0, -0.1, 1.0}).validate(&error));
  EXPECT_NE(error.find("a must"), std::string::npos);
  EXPECT_FALSE((BulgeSegment{1.0, 1.0, 3.5}).validate(&error));
  EXPECT_NE(error.find("alpha"), std::string::npos);
  EXPECT_FALSE((BulgeSegment{1.0, 1.0, INFINITY}).validate(&error));
  EXPECT_FALSE((BulgeSegment{1.0, 1.0, 1.0, {0.0, 1.0}}).validate(&error));
  EXPECT_NE(error.find("amplitudeRatio"), std::string::npos);
  EXPECT_FALSE((BulgeSegment{1.0, 1.0, 1.0, {1.0, std::nan("")}}).validate(&error));
  EXPECT_NE(error.find("angleRatio"), std::string::npos);
}

TEST(BulgeSegment, UniformParameterSamplesLieOnTheCurve) {
  const BulgeSegment s{4.0, 3.0, 1.0};
  const std::vector<glm::dvec2> pts = sampleBulge(s, 9, BulgeSampling::kUniformParameter);
  ASSERT_EQ(pts.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    const glm::dvec2 p = bulgePoint(s, i / 8.0);
    EXPECT_NEAR(pts[i].x, p.x, 1e-12);
    EXPECT_NEAR(pts[i].y, p.y, 1e-12);
  }
}

// For each sample, the dense-polyline arc length at the nearest dense point.
void expectEvenlySpaced(const BulgeSegment& s, const std::vector<glm::dvec2>& pts) {
  constexpr int kDense = 40000;
  std::vector<glm::dvec2> dense(kDense + 1);
  std::vector<double> cumulative(kDense + 1, 0.0);
  for (int i = 0; i <= kDense; ++i) {
    dense[i] = bulgePoint(s, double(i) / kDense);
    if (i > 0)
      cumulative[i] =
          cumulative[i - 1] + std::hypot(dense[i].x - dense[i - 1].x, dense[i].y - dense[i - 1].y);
  }
  const double total = cumulative.back();
  const int count = int(pts.size());
  for (int k = 0; k < count; ++k) {
    int best = 0;
    double bestDist = INFINITY;
    for (int i = 0; i <= kDense; ++i) {
      const double dist = std::hypot(dense[i].x - pts[k].x, dense[i].y - pts[k].y);
      if (dist < bestDist) bestDist = dist, best = i;
    }
    EXPECT_LT(bestDist, 1e-3 * total);  // on the curve
    EXPECT_NEAR(cumulative[best], total * k / (count - 1), 2e-4 * total) << "sample " << k;
  }
}

TEST(BulgeSegment, UniformArcLengthSamplesAreEvenlySpaced) {
  const BulgeSegment sym{6.0, 5.0, 1.4};
  const std::vector<glm::dvec2> a = sampleBulge(6.0, 5.0, 1.4, 11);
  ASSERT_EQ(a.size(), 11u);
  EXPECT_EQ(a.front(), glm::dvec2(0.0, 0.0));
  EXPECT_EQ(a.back(), glm::dvec2(6.0, 0.0));
  expectEvenlySpaced(sym, a);
  // Mirror-symmetric samples for the symmetric segment.
  for (int i = 0; i < 11; ++i) {
    EXPECT_NEAR(a[10 - i].x, 6.0 - a[i].x, 1e-9);
    EXPECT_NEAR(a[10 - i].y, a[i].y, 1e-9);
  }
  const BulgeSegment fold{6.0, 5.0, 1.4, BulgeAsymmetry::nasolabial()};
  const std::vector<glm::dvec2> b =
      sampleAsymmetricBulge(6.0, 5.0, 1.4, BulgeAsymmetry::nasolabial(), 7);
  ASSERT_EQ(b.size(), 7u);
  expectEvenlySpaced(fold, b);
  EXPECT_GT(std::abs(b[1].y - b[5].y), 0.05);  // the fold's samples are not mirrored
  // Two points: just the ends.
  const std::vector<glm::dvec2> ends = sampleBulge(sym, 2);
  EXPECT_EQ(ends[0], glm::dvec2(0.0, 0.0));
  EXPECT_EQ(ends[1], glm::dvec2(6.0, 0.0));
}

}  // namespace
}  // namespace mimic
