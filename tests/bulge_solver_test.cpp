// The inverse problem: given d, dReal (and a), find (a, α). Accuracy over the whole table
// domain checked against the exact arc length, the paper's branch rule, and every edge of the
// domain (flat, scaled, clamped, loops at rest, non-monotone α profiles, bad input).
#include "mimic/bulge/bulge_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace mimic {
namespace {

constexpr double kPi = std::numbers::pi;

const ArcLengthTable& table2D() {
  static const ArcLengthTable t = ArcLengthTable::build(ArcLengthTable::Options::paper2D()).value();
  return t;
}
const ArcLengthTable& table3D() {
  static const ArcLengthTable t = ArcLengthTable::build(ArcLengthTable::Options::paper3D()).value();
  return t;
}

double exactLength(const ArcLengthTable& t, double d, double a, double alpha) {
  return bulgeArcLengthAdaptive(BulgeSegment{d, a, alpha, t.options().asymmetry}).length;
}

struct Stats {
  double worst = 0.0;
  int aboveHalfPercent = 0;
  long evaluations = 0;
  int count = 0;
};

// Random queries over the table's whole domain: d and a anywhere in the box, dReal between d
// and the longest segment the table holds (a = aMax, α = alphaMax), half of them small
// dilatations (up to 30 %), where wrinkles live.
Stats runRandomQueries(const ArcLengthTable& t, int count, unsigned seed, bool polish,
                       bool randomAngleRange) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const ArcLengthTable::Options& o = t.options();
  BulgeSolverOptions options;
  options.polish = polish;
  Stats st;
  for (int n = 0; n < count; ++n) {
    BulgeQuery q;
    q.d = o.dMin + (o.dMax - o.dMin) * unit(rng);
    q.a = o.aMax * unit(rng);
    if (randomAngleRange) {
      q.alphaMin = (o.alphaMax - kPi / 2) * unit(rng);
      q.alphaMax = q.alphaMin + kPi / 2;
    }
    const double top = exactLength(t, q.d, o.aMax, q.alphaMax);
    q.dReal = n % 2 ? q.d + unit(rng) * (top - q.d) : std::min(top, q.d * (1.0 + 0.3 * unit(rng)));
    const BulgeSolution s = solveBulge(t, q, options);
    EXPECT_TRUE(s.ok()) << s.message;
    EXPECT_TRUE(std::isfinite(s.a) && std::isfinite(s.alpha));
    EXPECT_GE(s.alpha, q.alphaMin);
    EXPECT_LE(s.alpha, q.alphaMax);
    const double err = std::abs(exactLength(t, q.d, s.a, s.alpha) - q.dReal) / q.dReal;
    st.worst = std::max(st.worst, err);
    st.aboveHalfPercent += err > 0.005;
    st.evaluations += s.evaluations;
    ++st.count;
    if (!polish) {
      // Without polish the answer is the exact inverse of the interpolated table.
      EXPECT_NEAR(s.tableLength, q.dReal, 1e-9 * q.dReal)
          << "d " << q.d << " a " << q.a << " dReal " << q.dReal;
      EXPECT_NEAR(s.tableLength, s.scale * t.lookup(q.d / s.scale, s.a / s.scale, s.alpha),
                  1e-12 * q.dReal);
    }
  }
  return st;
}

TEST(BulgeSolver, HundredThousandRandomQueriesWithinHalfAPercent) {
  const Stats st = runRandomQueries(table2D(), 100000, 7, true, false);
  std::printf(
      "paper 2D grid + polish: worst relative error %.3g, %d/%d above 0.5 %%, %.2f exact "
      "evaluations per solve\n",
      st.worst, st.aboveHalfPercent, st.count, double(st.evaluations) / st.count);
  EXPECT_EQ(st.aboveHalfPercent, 0);
  EXPECT_LT(st.worst, 5e-5);
  EXPECT_LT(double(st.evaluations) / st.count, 6.0);  // the table's guess does its job
}

TEST(BulgeSolver, RandomQueriesOnCurvedSurfaceRanges) {
  // α in [alphaMin, alphaMin + π/2] inside the 3D table's [0, π], non-monotone part included.
  const Stats st = runRandomQueries(table3D(), 20000, 8, true, true);
  std::printf("paper 3D grid + polish: worst relative error %.3g\n", st.worst);
  EXPECT_EQ(st.aboveHalfPercent, 0);
}

TEST(BulgeSolver, RandomQueriesOnTheAsymmetricTable) {
  const ArcLengthTable fold = ArcLengthTable::build(ArcLengthTable::Options::asymmetric()).value();
  const Stats st = runRandomQueries(fold, 20000, 9, true, false);
  std::printf("asymmetric grid + polish: worst relative error %.3g\n", st.worst);
  EXPECT_EQ(st.aboveHalfPercent, 0);
}

TEST(BulgeSolver, PaperGridAloneIsTheExactTableInverseButCoarse) {
  const Stats st = runRandomQueries(table2D(), 20000, 7, false, false);
  std::printf(
      "paper 2D grid, no polish: worst relative error %.3g, %.1f %% of queries above "
      "0.5 %%\n",
      st.worst, 100.0 * st.aboveHalfPercent / st.count);
  EXPECT_EQ(st.evaluations, 0);  // table only
}

TEST(BulgeSolver, AngleBranchKeepsTheAmplitude) {
  // S(10, 10, π/2) ≈ 12.21 > 11: the paper interpolates α.
  const BulgeSolution s = solveBulge(table2D(), {10.0, 11.0, 10.0});
  EXPECT_EQ(s.status, BulgeStatus::kOk);
  EXPECT_EQ(s.branch, BulgeBranch::kAngle);
  EXPECT_EQ(s.a, 10.0);
  EXPECT_GT(s.alpha, 0.0);
  EXPECT_LT(s.alpha, kPi / 2);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.length, 11.0, 1e-4);
  EXPECT_NEAR(bulgeArcLength(10.0, s.a, s.alpha), 11.0, 1e-4);
  EXPECT_NEAR(s.tableLength, 11.0, 0.05);
}

TEST(BulgeSolver, AmplitudeBranchOnceTheRollIsVertical) {
  // S(10, 4, π/2) < 12: α stays at π/2 and a grows.
  ASSERT_LT(bulgeArcLength(10.0, 4.0, kPi / 2), 12.0);
  const BulgeSolution s = solveBulge(table2D(), {10.0, 12.0, 4.0});
  EXPECT_EQ(s.status, BulgeStatus::kOk);
  EXPECT_EQ(s.branch, BulgeBranch::kAmplitude);
  EXPECT_EQ(s.alpha, kPi / 2);
  EXPECT_GT(s.a, 4.0);
  EXPECT_NEAR(bulgeArcLength(10.0, s.a, s.alpha), 12.0, 1e-4);
  // The result does not depend on where a started, as long as it started low.
  const BulgeSolution s2 = solveBulge(table2D(), {10.0, 12.0, 1.0});
  EXPECT_NEAR(s2.a, s.a, 1e-4);
  // Needing a beyond the table's aMax is answered by scaling.
  const BulgeSolution far = solveBulge(table2D(), {10.0, 25.0, 4.0});
  EXPECT_EQ(far.status, BulgeStatus::kScaled);
  EXPECT_GT(far.a, 10.0);
  EXPECT_NEAR(bulgeArcLength(10.0, far.a, far.alpha), 25.0, 25.0 * 1e-5);
}

TEST(BulgeSolver, NoDilatationMeansFlat) {
  for (double dReal : {5.0, 4.0, 0.1}) {
    const BulgeSolution s = solveBulge(table2D(), {5.0, dReal, 3.0});
    EXPECT_EQ(s.status, BulgeStatus::kFlat);
    EXPECT_EQ(s.branch, BulgeBranch::kNone);
    EXPECT_EQ(s.a, 0.0);
    EXPECT_EQ(s.alpha, 0.0);
    EXPECT_EQ(s.length, 5.0);
  }
  BulgeQuery q{5.0, 5.0, 3.0, 0.4, 0.4 + kPi / 2};
  EXPECT_EQ(solveBulge(table3D(), q).alpha, 0.4);  // flat at the surface's own angle
}

TEST(BulgeSolver, ChordsOutsideTheTableAreScaledExactly) {
  for (double d : {1e-200, 0.001, 0.05, 25.0, 400.0, 1e200}) {
    const BulgeQuery q{d, 1.1 * d, 0.8 * d};
    const BulgeSolution s = solveBulge(table2D(), q);
    EXPECT_EQ(s.status, BulgeStatus::kScaled) << d;
    EXPECT_NE(s.scale, 1.0);
    EXPECT_NEAR(bulgeArcLength(d, s.a, s.alpha), 1.1 * d, 1e-5 * d) << d;
    // Homogeneity: the same shape as the query scaled into the table.
    const BulgeSolution ref = solveBulge(table2D(), {10.0, 11.0, 8.0});
    EXPECT_NEAR(s.alpha, ref.alpha, 1e-3);
    EXPECT_NEAR(s.a / d, ref.a / 10.0, 1e-3);
  }
  // Table-only mode scales too, and inverts the table exactly there.
  BulgeSolverOptions raw;
  raw.polish = false;
  const BulgeSolution s = solveBulge(table2D(), {40.2, 42.0, 20.0}, raw);
  EXPECT_EQ(s.status, BulgeStatus::kScaled);
  EXPECT_EQ(s.branch, BulgeBranch::kAngle);
  EXPECT_DOUBLE_EQ(s.scale, 2.0);
  EXPECT_NEAR(s.tableLength, 42.0, 1e-9);
  EXPECT_NEAR(s.tableLength, 2.0 * table2D().lookup(20.1, 10.0, s.alpha), 1e-9);
}

TEST(BulgeSolver, BeyondReachIsClampedNotGarbage) {
  // a/d is capped at aMax/dMin = 100 and S(1, 100, π/2) ≈ 50.
  for (bool polish : {true, false}) {
    BulgeSolverOptions o;
    o.polish = polish;
    const BulgeSolution s = solveBulge(table2D(), {1.0, 1000.0, 1.0}, o);
    EXPECT_EQ(s.status, BulgeStatus::kClamped);
    EXPECT_EQ(s.branch, BulgeBranch::kAmplitude);
    EXPECT_DOUBLE_EQ(s.a, 100.0);
    EXPECT_EQ(s.alpha, kPi / 2);
    EXPECT_LT(s.length, 1000.0);
    EXPECT_NEAR(s.length, bulgeArcLength(1.0, 100.0, kPi / 2), 0.02 * s.length);
    EXPECT_NE(s.message.find("beyond reach"), std::string::npos) << s.message;
  }
  // An input amplitude beyond reach is clamped first, then the solve goes on.
  const BulgeSolution s = solveBulge(table2D(), {1.0, 40.0, 1e6});
  EXPECT_EQ(s.status, BulgeStatus::kClamped);
  EXPECT_LE(s.a, 100.0);
  EXPECT_NEAR(bulgeArcLength(1.0, s.a, s.alpha), 40.0, 40.0 * 1e-5);
  EXPECT_NE(s.message.find("clamped"), std::string::npos);
}

TEST(BulgeSolver, LoopAtRestReducesTheAmplitude) {
  // a = 5d is a loop already at α = 0 (S(1, 5, 0) > 1.1): no α reaches 1.1 with that a.
  ASSERT_GT(bulgeArcLength(1.0, 5.0, 0.0), 1.1);
  for (bool polish : {true, false}) {
    BulgeSolverOptions o;
    o.polish = polish;
    const BulgeSolution s = solveBulge(table2D(), {1.0, 1.1, 5.0}, o);
    EXPECT_EQ(s.status, BulgeStatus::kReducedAmplitude);
    EXPECT_EQ(s.branch, BulgeBranch::kAmplitude);
    EXPECT_LT(s.a, 5.0);
    EXPECT_EQ(s.alpha, kPi / 2);
    EXPECT_NEAR(bulgeArcLength(1.0, s.a, s.alpha), 1.1, polish ? 1e-5 : 0.2);
  }
}

TEST(BulgeSolver, NonMonotoneProfileTakesTheFirstCrossing) {
  // a/d = 100 on [0, 0.65π]: S rises to ≈ 50.17 at 0.4π, dips to ≈ 50.05 at π/2, rises again;
  // 50.1 is crossed three times. The solver takes the first (α ≈ 0.39π).
  const ArcLengthTable& t = table3D();
  const BulgeQuery q{0.1, 5.01, 10.0, 0.0, 0.65 * kPi};
  for (bool polish : {true, false}) {
    BulgeSolverOptions o;
    o.polish = polish;
    const BulgeSolution s = solveBulge(t, q, o);
    EXPECT_EQ(s.branch, BulgeBranch::kAngle);
    EXPECT_LT(s.alpha, 0.41 * kPi);
    EXPECT_GT(s.alpha, 0.35 * kPi);
    if (polish) {
      EXPECT_NEAR(exactLength(t, 0.1, s.a, s.alpha), 5.01, 5.01 * 1e-5);
    }
  }
  // Past the hump of the 3D range (S peaks near 0.65π) the paper's rule still applies: when
  // S(alphaMax) is short of dReal the amplitude grows at alphaMax.
  const BulgeSolution s = solveBulge(t, {1.0, 1.24, 1.0, kPi / 2, kPi});
  EXPECT_EQ(s.branch, BulgeBranch::kAmplitude);
  EXPECT_EQ(s.alpha, kPi);
  EXPECT_GT(s.a, 1.0);
  EXPECT_NEAR(exactLength(t, 1.0, s.a, s.alpha), 1.24, 1e-5);
}

TEST(BulgeSolver, InvalidInputIsRefused) {
  const ArcLengthTable& t = table2D();
  const double nan = std::nan("");
  const std::vector<std::pair<BulgeQuery, const char*>> cases = {
      {{nan, 1.0, 1.0}, "d is not finite"},
      {{1.0, nan, 1.0}, "dReal is not finite"},
      {{1.0, 1.2, INFINITY}, "a is not finite"},
      {{-1.0, 1.2, 1.0}, "d must be > 0"},
      {{0.0, 1.2, 1.0}, "d must be > 0"},
      {{1.0, -1.0, 1.0}, "dReal must be > 0"},
      {{1.0, 1.2, -0.5}, "a must be >= 0"},
      {{1.0, 1.2, 1.0, 1.0, 0.5}, "alphaMin <= alphaMax"},
      {{1.0, 1.2, 1.0, 0.0, 2.0}, "the table's range"},
      {{1.0, 1.2, 1.0, -0.1, 1.0}, "0 <= alphaMin"}};
  for (const auto& [q, text] : cases) {
    const BulgeSolution s = solveBulge(t, q);
    EXPECT_EQ(s.status, BulgeStatus::kInvalidInput) << text;
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.a, 0.0);
    EXPECT_EQ(s.alpha, 0.0);
    EXPECT_NE(s.message.find(text), std::string::npos) << s.message;
  }
  BulgeSolverOptions bad;
  bad.relativeTolerance = 0.0;
  EXPECT_EQ(solveBulge(t, {1.0, 1.2, 1.0}, bad).status, BulgeStatus::kInvalidInput);
  bad = {};
  bad.quadratureTolerance = 1e-3;
  EXPECT_NE(solveBulge(t, {1.0, 1.2, 1.0}, bad).message.find("quadratureTolerance"),
            std::string::npos);
}

TEST(BulgeSolver, TighterToleranceIsHonoured) {
  BulgeSolverOptions o;
  o.relativeTolerance = 1e-9;
  o.quadratureTolerance = 1e-12;
  const BulgeSolution s = solveBulge(table2D(), {3.3, 3.9, 2.0}, o);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(bulgeArcLength(3.3, s.a, s.alpha), 3.9, 3.9 * 2e-9);
}

TEST(BulgeSolver, StatusNames) {
  EXPECT_STREQ(toString(BulgeStatus::kOk), "ok");
  EXPECT_STREQ(toString(BulgeStatus::kScaled), "scaled");
  EXPECT_STREQ(toString(BulgeStatus::kFlat), "flat");
  EXPECT_STREQ(toString(BulgeStatus::kReducedAmplitude), "reduced-amplitude");
  EXPECT_STREQ(toString(BulgeStatus::kClamped), "clamped");
  EXPECT_STREQ(toString(BulgeStatus::kInvalidInput), "invalid-input");
  EXPECT_STREQ(toString(BulgeBranch::kAngle), "angle");
  EXPECT_STREQ(toString(BulgeBranch::kAmplitude), "amplitude");
  EXPECT_STREQ(toString(BulgeBranch::kNone), "none");
}

}  // namespace
}  // namespace mimic
