#include "mimic/geometry/cardinal_spline.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace mimic {
namespace {

// A wavy, non-planar grid so that no property holds by accident of symmetry.
ControlGrid wavyGrid(int nu, int nv, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  ControlGrid g(nu, nv);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      g.at(i, j) = {i * 2.0 + jitter(rng), j * 1.5 + jitter(rng),
                    std::sin(0.7 * i) * std::cos(0.4 * j) * 3.0 + jitter(rng)};
  return g;
}

double dist(const glm::dvec3& a, const glm::dvec3& b) {
  return glm::length(a - b);
}

TEST(CardinalBasis, PartitionOfUnityAndInterpolation) {
  for (double s : {0.2, 0.5, 0.9}) {
    for (double t = 0.0; t <= 1.0; t += 0.125) {
      const CardinalBasis b = cardinalBasis(t, s);
      EXPECT_NEAR(b.w[0] + b.w[1] + b.w[2] + b.w[3], 1.0, 1e-14);
      EXPECT_NEAR(b.dw[0] + b.dw[1] + b.dw[2] + b.dw[3], 0.0, 1e-14);
    }
    const CardinalBasis b0 = cardinalBasis(0.0, s), b1 = cardinalBasis(1.0, s);
    EXPECT_NEAR(b0.w[1], 1.0, 1e-12);
    EXPECT_NEAR(b1.w[2], 1.0, 1e-12);
    // End tangents are s * (P2 - P0) and s * (P3 - P1): the Cardinal definition.
    EXPECT_NEAR(b0.dw[0], -s, 1e-12);
    EXPECT_NEAR(b0.dw[2], s, 1e-12);
    EXPECT_NEAR(b1.dw[1], -s, 1e-12);
    EXPECT_NEAR(b1.dw[3], s, 1e-12);
  }
}

TEST(CardinalBasis, TensionHalfIsCatmullRom) {
  // Catmull-Rom written independently: 0.5 * (2P1 + (-P0+P2)t + (2P0-5P1+4P2-P3)t^2 + ...).
  const double p[4] = {0.3, -1.2, 2.5, 0.7};
  for (double t = 0.0; t <= 1.0; t += 0.1) {
    const double cr =
        0.5 * (2 * p[1] + (-p[0] + p[2]) * t + (2 * p[0] - 5 * p[1] + 4 * p[2] - p[3]) * t * t +
               (-p[0] + 3 * p[1] - 3 * p[2] + p[3]) * t * t * t);
    const CardinalBasis b = cardinalBasis(t, 0.5);
    EXPECT_NEAR(b.w[0] * p[0] + b.w[1] * p[1] + b.w[2] * p[2] + b.w[3] * p[3], cr, 1e-14);
  }
}

TEST(CardinalSurface, InterpolatesInteriorControlPoints) {
  for (double tension : {0.3, 0.5, 0.8}) {
    const ControlGrid g = wavyGrid(8, 7);
    const CardinalSurface s(&g, tension);
    for (int j = 1; j < g.nv - 1; ++j)
      for (int i = 1; i < g.nu - 1; ++i)
        EXPECT_LT(dist(s.position(i - 1, j - 1), g.at(i, j)), 1e-12) << i << "," << j;
  }
}

TEST(CardinalSurface, C1AcrossPatchBoundaries) {
  const ControlGrid g = wavyGrid(8, 7);
  const CardinalSurface s(&g, 0.5);
  for (int pu = 0; pu + 1 < g.patchesU(); ++pu) {
    for (double t : {0.0, 0.3, 0.77, 1.0}) {
      for (int pv = 0; pv < g.patchesV(); ++pv) {
        const SurfacePoint left = s.evaluatePatch(pu, pv, 1.0, t);
        const SurfacePoint right = s.evaluatePatch(pu + 1, pv, 0.0, t);
        EXPECT_LT(dist(left.position, right.position), 1e-12);
        EXPECT_LT(dist(left.du, right.du), 1e-12);
        EXPECT_LT(dist(left.dv, right.dv), 1e-12);
      }
    }
  }
  for (int pv = 0; pv + 1 < g.patchesV(); ++pv) {
    for (double t : {0.0, 0.41, 1.0}) {
      const SurfacePoint below = s.evaluatePatch(2, pv, t, 1.0);
      const SurfacePoint above = s.evaluatePatch(2, pv + 1, t, 0.0);
      EXPECT_LT(dist(below.position, above.position), 1e-12);
      EXPECT_LT(dist(below.dv, above.dv), 1e-12);
    }
  }
}

TEST(CardinalSurface, DerivativesMatchFiniteDifferences) {
  const ControlGrid g = wavyGrid(9, 8);
  const CardinalSurface s(&g, 0.6);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> du(0.01, s.uMax() - 0.01), dv(0.01, s.vMax() - 0.01);
  const double h = 1e-6;
  for (int k = 0; k < 200; ++k) {
    const double u = du(rng), v = dv(rng);
    const SurfacePoint p = s.evaluate(u, v);
    const glm::dvec3 fu = (s.position(u + h, v) - s.position(u - h, v)) / (2 * h);
    const glm::dvec3 fv = (s.position(u, v + h) - s.position(u, v - h)) / (2 * h);
    EXPECT_LT(dist(p.du, fu), 1e-6);
    EXPECT_LT(dist(p.dv, fv), 1e-6);
    EXPECT_NEAR(glm::length(p.normal), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(p.normal, p.du), 0.0, 1e-9);
    EXPECT_NEAR(glm::dot(p.normal, p.dv), 0.0, 1e-9);
  }
}

TEST(CardinalSurface, NormalFollowsRightHandedUV) {
  // A flat grid in the XY plane with u along +X and v along +Y must face +Z.
  ControlGrid g(5, 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) g.at(i, j) = {double(i), double(j), 0.0};
  const CardinalSurface s(&g);
  EXPECT_NEAR(s.evaluate(0.5, 1.2).normal.z, 1.0, 1e-12);
  // And it reproduces the plane exactly (linear precision).
  EXPECT_LT(dist(s.position(0.25, 1.5), {1.25, 2.5, 0.0}), 1e-12);
}

TEST(CardinalSurface, IsolinesLieOnTheSurface) {
  const ControlGrid g = wavyGrid(8, 8);
  const CardinalSurface s(&g, 0.5);
  const auto line = s.isoline(IsoAxis::U, 2.0, 0.5, 3.5, 31);
  ASSERT_EQ(line.size(), 31u);
  for (size_t k = 0; k < line.size(); ++k) {
    const double v = 0.5 + 3.0 * double(k) / 30.0;
    EXPECT_LT(dist(line[k], s.position(2.0, v)), 1e-12);
  }
  // A 0-isoline passes through the control points of its knot line.
  const auto row = s.isoline(IsoAxis::V, 3.0, 0.0, s.uMax(), int(s.uMax()) + 1);
  for (int i = 0; i <= int(s.uMax()); ++i) EXPECT_LT(dist(row[size_t(i)], g.at(i + 1, 4)), 1e-12);
}

TEST(CardinalSurface, ClampsOutsideTheDomain) {
  const ControlGrid g = wavyGrid(6, 6);
  const CardinalSurface s(&g);
  EXPECT_LT(dist(s.position(-3.0, 1.0), s.position(0.0, 1.0)), 1e-12);
  EXPECT_LT(dist(s.position(s.uMax() + 2, 1.0), s.position(s.uMax(), 1.0)), 1e-12);
}

}  // namespace
}  // namespace mimic
