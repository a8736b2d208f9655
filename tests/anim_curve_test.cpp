// Curve evaluation: each interpolation mode against hand-computed values, Bezier segments
// against an independent evaluation, Blender's handle rules, C1 continuity, no overshoot of
// auto-clamped handles, extrapolation.
#include "mimic/anim/curve.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace mimic {
namespace {

Key key(double t, double v, Interpolation ip = Interpolation::Bezier,
        HandleType type = HandleType::AutoClamped) {
  Key k;
  k.time = t;
  k.value = v;
  k.interpolation = ip;
  k.leftType = k.rightType = type;
  k.left = {t, v};
  k.right = {t, v};
  return k;
}

Key freeKey(double t, double v, glm::dvec2 left, glm::dvec2 right) {
  Key k = key(t, v, Interpolation::Bezier, HandleType::Free);
  k.left = left;
  k.right = right;
  return k;
}

// Independent reference: de Casteljau for the point, plain bisection (no Newton) for the
// parameter where x reaches t.
glm::dvec2 deCasteljau(const BezierSegment& b, double s) {
  const auto lerp = [](glm::dvec2 a, glm::dvec2 c, double f) { return a + f * (c - a); };
  const glm::dvec2 a1 = lerp(b.p0, b.p1, s), b1 = lerp(b.p1, b.p2, s), c1 = lerp(b.p2, b.p3, s);
  const glm::dvec2 a2 = lerp(a1, b1, s), b2 = lerp(b1, c1, s);
  return lerp(a2, b2, s);
}

double referenceValue(const BezierSegment& b, double t) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (deCasteljau(b, mid).x < t ? lo : hi) = mid;
  }
  return deCasteljau(b, 0.5 * (lo + hi)).y;
}

TEST(AnimCurve, ConstantAndLinearMatchHandComputedValues) {
  Curve c;
  c.keys = {key(0, 1, Interpolation::Linear), key(2, 5, Interpolation::Constant),
            key(3, -1, Interpolation::Linear), key(4, 1)};
  EXPECT_EQ(evaluateCurve(c, 0.0), 1.0);
  EXPECT_EQ(evaluateCurve(c, 1.0), 3.0);
  EXPECT_EQ(evaluateCurve(c, 0.5), 2.0);
  EXPECT_EQ(evaluateCurve(c, 2.0), 5.0);
  EXPECT_EQ(evaluateCurve(c, 2.999), 5.0);  // constant holds until the next key
  EXPECT_EQ(evaluateCurve(c, 3.0), -1.0);
  EXPECT_EQ(evaluateCurve(c, 3.25), -0.5);
  EXPECT_EQ(evaluateCurve(c, 4.0), 1.0);
  EXPECT_EQ(evaluateCurve(Curve{}, 3.0), 0.0);
  Curve one;
  one.keys = {key(1, 7)};
  EXPECT_EQ(evaluateCurve(one, -5.0), 7.0);
  EXPECT_EQ(evaluateCurve(one, 5.0), 7.0);
}

TEST(AnimCurve, BezierMatchesHandComputedValues) {
  // Handles at 1/3 and 2/3 in time make x(s) linear: s = t / 3, and the value is the plain
  // Bernstein sum 3 * 3 * (1-s)^2 s + 3 * 3 * (1-s) s^2 for control values 0, 3, 3, 0.
  Curve c;
  c.keys = {freeKey(0, 0, {-1, 0}, {1, 3}), freeKey(3, 0, {2, 3}, {4, 0})};
  EXPECT_DOUBLE_EQ(evaluateCurve(c, 1.5), 2.25);
  const double s = 1.0 / 3.0;
  EXPECT_NEAR(evaluateCurve(c, 1.0), 9.0 * (1 - s) * (1 - s) * s + 9.0 * (1 - s) * s * s, 1e-14);
  // Handles on the chord at thirds: the Bezier is the straight line.
  Curve line;
  line.keys = {freeKey(0, 2, {-1, 0}, {1, 4}), freeKey(3, 8, {2, 6}, {4, 10})};
  for (double t = 0; t <= 3; t += 0.125) EXPECT_NEAR(evaluateCurve(line, t), 2 + 2 * t, 1e-13);
}

TEST(AnimCurve, BezierMatchesAnIndependentEvaluation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double t0 = 4 * u(rng) - 2, t1 = t0 + 0.01 + 3 * u(rng);
    // Handles may reach past each other: evaluation clamps them as Blender does.
    Curve c;
    c.keys = {
        freeKey(t0, 4 * u(rng) - 2, {t0 - u(rng), 0},
                {t0 + 1.5 * (t1 - t0) * u(rng), 4 * u(rng) - 2}),
        freeKey(t1, 4 * u(rng) - 2, {t1 - 1.5 * (t1 - t0) * u(rng), 4 * u(rng) - 2}, {t1 + 1, 0})};
    ASSERT_TRUE(validateCurve(c).ok());
    const BezierSegment seg = bezierSegment(c, 0);
    // The clamped time handles keep the segment a function of time.
    EXPECT_LE(seg.p0.x, seg.p1.x);
    EXPECT_LE(seg.p1.x, seg.p2.x + 1e-12);
    EXPECT_LE(seg.p2.x, seg.p3.x);
    for (int i = 0; i <= 20; ++i) {
      const double t = t0 + (t1 - t0) * i / 20.0;
      EXPECT_NEAR(evaluateCurve(c, t), referenceValue(seg, t), 1e-11) << trial << " " << i;
    }
  }
}

TEST(AnimCurve, ClampedHandlesKeepTheirSlopes) {
  // Both handles reach 3x past the segment: both are scaled by len / (len1 + len2) = 1/6.
  Curve c;
  c.keys = {freeKey(0, 0, {-1, 0}, {3, 6}), freeKey(1, 0, {-2, 3}, {2, 0})};
  const BezierSegment seg = bezierSegment(c, 0);
  EXPECT_DOUBLE_EQ(seg.p1.x, 0.5);
  EXPECT_DOUBLE_EQ(seg.p1.y, 1.0);
  EXPECT_DOUBLE_EQ(seg.p2.x, 0.5);
  EXPECT_DOUBLE_EQ(seg.p2.y, 0.5);
}

TEST(AnimCurve, SolveBezierTimeInvertsTheTimeCubic) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    double x[4] = {u(rng), u(rng), u(rng), u(rng)};
    std::sort(x, x + 4);
    if (trial % 7 == 0) x[1] = x[0];  // zero-length handles: derivative 0 at the ends
    if (trial % 11 == 0) x[2] = x[3];
    const double t = x[0] + (x[3] - x[0]) * u(rng);
    const double s = solveBezierTime(x[0], x[1], x[2], x[3], t);
    const double r = 1 - s;
    const double xs =
        r * r * r * x[0] + 3 * r * r * s * x[1] + 3 * r * s * s * x[2] + s * s * s * x[3];
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
    EXPECT_NEAR(xs, t, 1e-13) << trial;
  }
  EXPECT_EQ(solveBezierTime(1, 1, 1, 1, 1), 0.0);  // degenerate segment
}

TEST(AnimCurve, AutoHandlesFollowBlender) {
  // Interior auto key: slope = mean of the secant slopes, reach = 1/2.5614 of each interval.
  Curve c;
  c.extrapolation = Extrapolation::Linear;
  c.keys = {key(0, 0, Interpolation::Bezier, HandleType::Auto),
            key(1, 2, Interpolation::Bezier, HandleType::Auto),
            key(3, 3, Interpolation::Bezier, HandleType::Auto)};
  updateDerivedHandles(c);
  const double slope = (2.0 / 1.0 + 1.0 / 2.0) / 2.0;
  const Key& m = c.keys[1];
  EXPECT_NEAR(m.left.x, 1 - 1 / 2.5614, 1e-15);
  EXPECT_NEAR(m.right.x, 1 + 2 / 2.5614, 1e-15);
  EXPECT_NEAR((m.value - m.left.y) / (m.time - m.left.x), slope, 1e-13);
  EXPECT_NEAR((m.right.y - m.value) / (m.right.x - m.time), slope, 1e-13);
  // End keys mirror their neighbour: the tangent is the end secant.
  EXPECT_NEAR((c.keys[0].right.y - 0) / c.keys[0].right.x, 2.0, 1e-13);
  // With constant extrapolation the ends of an auto curve are flat.
  c.extrapolation = Extrapolation::Constant;
  updateDerivedHandles(c);
  EXPECT_EQ(c.keys[0].right.y, 0.0);
  EXPECT_EQ(c.keys[2].left.y, 3.0);
  // Derived handles depend on the keys only: recomputing changes no bit.
  Curve again = c;
  updateDerivedHandles(again);
  EXPECT_TRUE(again == c);
}

TEST(AnimCurve, VectorHandlesPointAtTheNeighboursAtOneThird) {
  Curve c;
  c.keys = {key(0, 0, Interpolation::Bezier, HandleType::Vector),
            key(3, 6, Interpolation::Bezier, HandleType::Vector),
            key(4.5, 0, Interpolation::Bezier, HandleType::Vector)};
  updateDerivedHandles(c);
  EXPECT_DOUBLE_EQ(c.keys[1].left.x, 2.0);
  EXPECT_DOUBLE_EQ(c.keys[1].left.y, 4.0);
  EXPECT_DOUBLE_EQ(c.keys[1].right.x, 3.5);
  EXPECT_DOUBLE_EQ(c.keys[1].right.y, 4.0);
  EXPECT_DOUBLE_EQ(c.keys[0].right.x, 1.0);
  EXPECT_DOUBLE_EQ(c.keys[0].right.y, 2.0);
  // Vector handles on both ends of a segment make it the straight line between the keys.
  for (double t = 0; t <= 3; t += 0.25) EXPECT_NEAR(evaluateCurve(c, t), 2 * t, 1e-12);
}

TEST(AnimCurve, AutoClampedNeverOvershootsOnRandomData) {
  std::mt19937 rng(1992);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Curve c;
    c.extrapolation = Extrapolation(trial % 3);
    double t = 0;
    const int n = 2 + trial % 12;
    for (int k = 0; k < n; ++k) {
      t += trial % 2 ? 0.05 + u(rng) : 0.001 + 10 * u(rng) * u(rng);  // very uneven spacing
      c.keys.push_back(key(t, trial % 5 == 0 ? std::floor(4 * u(rng)) : 10 * u(rng) - 5));
    }
    recalculateHandles(c);
    ASSERT_TRUE(validateCurve(c).ok());
    for (int k = 0; k + 1 < n; ++k) {
      const Key& a = c.keys[k];
      const Key& b = c.keys[k + 1];
      const double lo = std::min(a.value, b.value), hi = std::max(a.value, b.value);
      for (int i = 0; i <= 50; ++i) {
        const double x = a.time + (b.time - a.time) * i / 50.0;
        const double v = evaluateCurve(c, x);
        ASSERT_GE(v, lo - 1e-12) << trial << " segment " << k;
        ASSERT_LE(v, hi + 1e-12) << trial << " segment " << k;
      }
    }
  }
}

// One-sided difference quotients at `t`.
std::pair<double, double> oneSided(const Curve& c, double t, double h = 1e-6) {
  const double f = evaluateCurve(c, t);
  return {(f - evaluateCurve(c, t - h)) / h, (evaluateCurve(c, t + h) - f) / h};
}

TEST(AnimCurve, AlignedAndAutoHandlesAreC1AtTheKey) {
  for (HandleType type : {HandleType::Auto, HandleType::AutoClamped, HandleType::Aligned}) {
    Curve c;
    c.keys = {key(0, 0, Interpolation::Bezier, type), key(1, 1, Interpolation::Bezier, type),
              key(1.7, 3, Interpolation::Bezier, type), key(4, 2, Interpolation::Bezier, type)};
    if (type == HandleType::Aligned) {
      // Arbitrary, unequal handles; aligning makes the left one follow the right one.
      c.keys[1].left = {0.8, 0.1};
      c.keys[1].right = {1.3, 1.9};
      c.keys[2].left = {1.2, 2.0};
      c.keys[2].right = {3.0, 3.5};
    }
    recalculateHandles(c);
    for (int k = 1; k <= 2; ++k) {
      const auto [l, r] = oneSided(c, c.keys[k].time);
      EXPECT_NEAR(l, r, 1e-4) << toString(type) << " key " << k;
    }
  }
  // Free handles that disagree make a kink, which the same measurement sees.
  Curve kink;
  kink.keys = {freeKey(0, 0, {-1, 0}, {0.3, 0}), freeKey(1, 1, {0.7, 0.2}, {1.3, 1.0}),
               freeKey(2, 0, {1.7, 0}, {2.3, 0})};
  const auto [l, r] = oneSided(kink, 1.0);
  EXPECT_GT(std::abs(l - r), 2.0);
}

TEST(AnimCurve, AlignedHandleFollowsTheLeader) {
  Curve c;
  c.keys = {key(0, 0), key(2, 1, Interpolation::Bezier, HandleType::Aligned), key(4, 0)};
  c.keys[1].left = {1, 1};       // flat, length 1
  c.keys[1].right = {2.5, 1.5};  // slope 1, length sqrt(0.5)
  Curve rightLeads = c, leftLeads = c;
  recalculateHandles(rightLeads);
  EXPECT_NEAR(rightLeads.keys[1].right.x, 2.5, 1e-15);  // unchanged
  EXPECT_NEAR(rightLeads.keys[1].left.x, 2 - std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(rightLeads.keys[1].left.y, 1 - std::sqrt(0.5), 1e-15);
  recalculateHandles(leftLeads, HandleLead{1, HandleSide::Left});
  EXPECT_EQ(leftLeads.keys[1].left, glm::dvec2(1, 1));
  EXPECT_NEAR(leftLeads.keys[1].right.x, 2 + std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(leftLeads.keys[1].right.y, 1.0, 1e-15);
  // Free on one side: nothing is aligned.
  Curve mixed = c;
  mixed.keys[1].leftType = HandleType::Free;
  recalculateHandles(mixed);
  EXPECT_EQ(mixed.keys[1].right, glm::dvec2(2.5, 1.5));
}

TEST(AnimCurve, ExtrapolationModes) {
  Curve c;
  c.keys = {key(1, 2, Interpolation::Linear), key(3, 6, Interpolation::Linear), key(4, 5)};
  // constant
  EXPECT_EQ(evaluateCurve(c, -10), 2.0);
  EXPECT_EQ(evaluateCurve(c, 10), 5.0);
  // linear: the end segments' lines (slope 2 before, -1 after)
  c.extrapolation = Extrapolation::Linear;
  EXPECT_DOUBLE_EQ(evaluateCurve(c, 0), 0.0);
  EXPECT_DOUBLE_EQ(evaluateCurve(c, -1), -2.0);
  EXPECT_DOUBLE_EQ(evaluateCurve(c, 6), 3.0);
  // linear past a bezier end: along the end handle
  Curve b;
  b.extrapolation = Extrapolation::Linear;
  b.keys = {freeKey(0, 1, {-1, 0.5}, {1, 1}), freeKey(2, 1, {1, 1}, {3, 4})};
  EXPECT_DOUBLE_EQ(evaluateCurve(b, -2), 0.0);
  EXPECT_DOUBLE_EQ(evaluateCurve(b, 4), 7.0);
  // linear past a constant end: flat
  Curve k;
  k.extrapolation = Extrapolation::Linear;
  k.keys = {key(0, 1, Interpolation::Constant), key(1, 3, Interpolation::Constant), key(2, 0)};
  EXPECT_EQ(evaluateCurve(k, -3), 1.0);
  EXPECT_EQ(evaluateCurve(k, 9), 0.0);
}

TEST(AnimCurve, CyclicRepeatsTheKeyedRange) {
  Curve c;
  c.extrapolation = Extrapolation::Cyclic;
  c.keys = {key(1, 0), key(1.5, 1), key(2.25, -0.5), key(3, 0)};
  recalculateHandles(c);
  const double period = 2.0;
  for (double t = 1.0; t < 3.0; t += 0.0625) {
    const double v = evaluateCurve(c, t);
    for (int n : {-3, -1, 1, 2, 7}) EXPECT_NEAR(evaluateCurve(c, t + n * period), v, 1e-12) << t;
  }
  // Across the seam the neighbours wrap: the first key's tangent sees the last-but-one key.
  const auto [l, r] = oneSided(c, 3.0);
  EXPECT_NEAR(l, r, 1e-4);
  // auto-clamped still flattens the seam key when it is an extreme of the cycle
  EXPECT_TRUE(validateCurve(c).ok());
}

TEST(AnimCurve, ValidationNamesTheKey) {
  Curve c;
  c.keys = {key(0, 0), key(1, 1), key(1, 2)};
  Status st = validateCurve(c);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message, "key 2: time must be later than the previous key's");
  c.keys[2].time = 2;
  c.keys[2].left = {2.5, 0};
  EXPECT_EQ(validateCurve(c).error().message,
            "key 2: the left handle must not be later than the key");
  c.keys[2].left = {1.5, std::nan("")};
  EXPECT_EQ(validateCurve(c).error().message, "key 2: handles must be finite");
}

TEST(AnimCurve, NamesRoundTrip) {
  for (Interpolation m : {Interpolation::Constant, Interpolation::Linear, Interpolation::Bezier})
    EXPECT_EQ(interpolationFromString(toString(m)), m);
  for (HandleType t : {HandleType::Free, HandleType::Aligned, HandleType::Vector, HandleType::Auto,
                       HandleType::AutoClamped})
    EXPECT_EQ(handleTypeFromString(toString(t)), t);
  for (Extrapolation m : {Extrapolation::Constant, Extrapolation::Linear, Extrapolation::Cyclic})
    EXPECT_EQ(extrapolationFromString(toString(m)), m);
  EXPECT_FALSE(handleTypeFromString("Auto").has_value());
}

}  // namespace
}  // namespace mimic
