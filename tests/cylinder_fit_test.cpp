// Tests for the cylinder fit (paper §3.1, eqs. 1-7): the residuals and gradients against
// independent numerical differentiation, recovery of known cylinders, invariances, gauge
// handling, degenerate input, bad-start detection, and the `mimic fit-cylinder` command.
#include "mimic/geometry/cylinder_fit.h"

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace mimic {
namespace {

constexpr double kPi = 3.14159265358979323846;

double deg(double radians) {
  return radians * 180.0 / kPi;
}
double rad(double degrees) {
  return degrees * kPi / 180.0;
}

double lineAngleDeg(const glm::dvec3& a, const glm::dvec3& b) {
  return deg(std::acos(std::min(1.0, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))))));
}

glm::dvec3 orthogonalTo(const glm::dvec3& a) {
  const glm::dvec3 h = std::abs(a.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(a, h));
}

// Rotation of v by `angle` radians about unit `axis` (Rodrigues), independent of the library.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle) {
  const glm::dvec3 k = glm::normalize(axis);
  return v * std::cos(angle) + glm::cross(k, v) * std::sin(angle) +
         k * glm::dot(k, v) * (1.0 - std::cos(angle));
}

struct ArcSpec {
  glm::dvec3 origin{0.0};
  glm::dvec3 axis{0, 1, 0};
  glm::dvec3 front{0, 0, 1};  // the middle of the arc
  double radius = 80.0;
  double arcDeg = 120.0;
  double height = 150.0;
  double noise = 0.005;  // Gaussian radial noise, fraction of the radius
  int count = 2000;
  unsigned seed = 7;
};

// Points on a partial cylinder, like a face: uniformly over the arc and the height.
std::vector<glm::dvec3> arcPoints(const ArcSpec& a) {
  std::mt19937 rng(a.seed);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  std::normal_distribution<double> gauss(0.0, a.noise * a.radius);
  const glm::dvec3 ax = glm::normalize(a.axis);
  const glm::dvec3 f = glm::normalize(a.front - glm::dot(a.front, ax) * ax);
  const glm::dvec3 s = glm::cross(ax, f);
  std::vector<glm::dvec3> pts;
  for (int i = 0; i < a.count; ++i) {
    const double th = uni(rng) * rad(a.arcDeg), h = uni(rng) * a.height;
    const double rho = a.radius + (a.noise > 0 ? gauss(rng) : 0.0);
    pts.push_back(a.origin + h * ax + rho * (std::cos(th) * f + std::sin(th) * s));
  }
  return pts;
}

// Distance from p to the line (o, unit a), computed directly.
double distanceToAxis(const glm::dvec3& p, const glm::dvec3& o, const glm::dvec3& a) {
  return glm::length(glm::cross(p - o, glm::normalize(a)));
}

// ---------------------------------------------------------------------------------------------
// The energy and its derivatives.

TEST(CylinderResidual, NormalizedIsSquaredDistanceMinusRadiusSquaredAndPaperScalesWithD) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const glm::dvec3 p(u(rng) * 50, u(rng) * 50, u(rng) * 50), g(u(rng) * 10, u(rng), u(rng));
    const glm::dvec3 d(u(rng), u(rng), 1.0 + std::abs(u(rng)));
    const double r = 30.0 + 10.0 * u(rng);
    const double dist = distanceToAxis(p, g, d);
    const double nrm = cylinderResidual(p, g, d, r, CylinderEnergy::Normalized);
    const double pap = cylinderResidual(p, g, d, r, CylinderEnergy::Paper);
    EXPECT_NEAR(nrm, dist * dist - r * r, 1e-9 * (dist * dist + r * r));
    EXPECT_NEAR(pap, nrm * glm::dot(d, d), 1e-9 * std::abs(pap) + 1e-9);
  }
}

// Central differences with a step relative to each parameter, in the test, not the library.
CylinderResidualJacobian centralDifferences(const glm::dvec3& p, const glm::dvec3& g,
                                            const glm::dvec3& d, double r, CylinderEnergy e) {
  auto f = [&](glm::dvec3 gg, glm::dvec3 dd, double rr) {
    return cylinderResidual(p, gg, dd, rr, e);
  };
  CylinderResidualJacobian j;
  for (int c = 0; c < 3; ++c) {
    glm::dvec3 step(0.0);
    step[c] = 1e-5 * std::max(1.0, std::abs(g[c]));
    j.dG[c] = (f(g + step, d, r) - f(g - step, d, r)) / (2.0 * step[c]);
    step[c] = 1e-6 * std::max(1.0, std::abs(d[c]));
    j.dD[c] = (f(g, d + step, r) - f(g, d - step, r)) / (2.0 * step[c]);
  }
  const double h = 1e-6 * std::max(1.0, r);
  j.dR = (f(g, d, r + h) - f(g, d, r - h)) / (2.0 * h);
  return j;
}

class CylinderEnergyTest : public ::testing::TestWithParam<CylinderEnergy> {};

TEST_P(CylinderEnergyTest, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const glm::dvec3 p(u(rng) * 100, u(rng) * 100, u(rng) * 100);
    const glm::dvec3 g(u(rng) * 20, u(rng) * 20, u(rng) * 20);
    const glm::dvec3 d(u(rng), u(rng), u(rng) + 2.0);
    const double r = 50.0 + 30.0 * u(rng);
    CylinderResidualJacobian a;
    cylinderResidual(p, g, d, r, GetParam(), &a);
    const CylinderResidualJacobian n = centralDifferences(p, g, d, r, GetParam());
    const double scale = std::max({glm::length(a.dG), glm::length(a.dD), std::abs(a.dR)});
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(a.dG[c], n.dG[c], 1e-6 * scale) << "trial " << trial << " dG" << c;
      EXPECT_NEAR(a.dD[c], n.dD[c], 1e-6 * scale) << "trial " << trial << " dD" << c;
    }
    EXPECT_NEAR(a.dR, n.dR, 1e-6 * scale) << "trial " << trial;
  }
}

TEST_P(CylinderEnergyTest, SolverJacobianMatchesCeresNumericDiff) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<glm::dvec3> pts;
    for (int i = 0; i < 40; ++i) pts.emplace_back(u(rng) * 90, u(rng) * 90, u(rng) * 90);
    const glm::dvec3 g(u(rng) * 10, u(rng) * 10, u(rng) * 10);
    const glm::dvec3 d(u(rng), 1.5 + u(rng), u(rng));
    const double r = 60.0 + 20.0 * u(rng);
    Expected<CylinderJacobianCheck> check = checkCylinderJacobian(pts, g, d, r, GetParam());
    ASSERT_TRUE(check) << check.error().message;
    EXPECT_EQ(check->rows, pts.size());
    EXPECT_LT(check->maxRelativeError, 1e-7) << "trial " << trial;
  }
}

TEST_P(CylinderEnergyTest, JacobianCheckRefusesInvalidParameters) {
  const std::vector<glm::dvec3> pts = {{1, 2, 3}};
  EXPECT_FALSE(checkCylinderJacobian(pts, glm::dvec3(NAN), glm::dvec3(0, 1, 0), 1.0, GetParam()));
  EXPECT_FALSE(checkCylinderJacobian(pts, glm::dvec3(0.0), glm::dvec3(0.0), 1.0, GetParam()));
  EXPECT_FALSE(checkCylinderJacobian({}, glm::dvec3(0.0), glm::dvec3(0, 1, 0), 1.0, GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Energies, CylinderEnergyTest,
                         ::testing::Values(CylinderEnergy::Paper, CylinderEnergy::Normalized),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(CylinderEnergy, PaperGradientEquations2To7MatchNumericGradientOfEquation1) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<glm::dvec3> pts;
  for (int i = 0; i < 30; ++i) pts.emplace_back(u(rng) * 80, u(rng) * 80, u(rng) * 80);
  const glm::dvec3 g(3, -4, 5), d(0.3, -0.2, 1.0);
  const double r = 55.0;
  const CylinderEnergyGradient grad = paperEnergyGradient(pts, g, d, r);
  auto E = [&](glm::dvec3 gg, glm::dvec3 dd, double rr) {
    return cylinderEnergy(pts, gg, dd, rr, CylinderEnergy::Paper);
  };
  // Independent numeric gradient of eq. 1.
  for (int c = 0; c < 3; ++c) {
    glm::dvec3 s(0.0);
    s[c] = 1e-4;
    const double dGc = (E(g + s, d, r) - E(g - s, d, r)) / 2e-4;
    s[c] = 1e-7;
    const double dDc = (E(g, d + s, r) - E(g, d - s, r)) / 2e-7;
    EXPECT_NEAR(grad.dG[c], dGc, 1e-6 * std::abs(dGc) + 1e-3) << c;
    EXPECT_NEAR(grad.dD[c], dDc, 1e-6 * std::abs(dDc) + 1e-3) << c;
  }
  const double dR = (E(g, d, r + 1e-4) - E(g, d, r - 1e-4)) / 2e-4;
  EXPECT_NEAR(grad.dR, dR, 1e-6 * std::abs(dR));
  // And eqs. 2-7 are 2 sum r_i dr_i: the solver's per-residual Jacobian agrees.
  CylinderEnergyGradient sum;
  for (const glm::dvec3& p : pts) {
    CylinderResidualJacobian j;
    const double ri = cylinderResidual(p, g, d, r, CylinderEnergy::Paper, &j);
    sum.dG += 2.0 * ri * j.dG;
    sum.dD += 2.0 * ri * j.dD;
    sum.dR += 2.0 * ri * j.dR;
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sum.dG[c], grad.dG[c], 1e-9 * std::abs(grad.dG[c]) + 1e-6);
    EXPECT_NEAR(sum.dD[c], grad.dD[c], 1e-9 * std::abs(grad.dD[c]) + 1e-6);
  }
  EXPECT_NEAR(sum.dR, grad.dR, 1e-9 * std::abs(grad.dR));
}

TEST(CylinderEnergy, EnergyIsZeroOnAnExactCylinderWhateverPointOfTheAxisIsG) {
  ArcSpec spec;
  spec.noise = 0.0;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  for (double t : {-100.0, 0.0, 37.0})
    for (CylinderEnergy e : {CylinderEnergy::Paper, CylinderEnergy::Normalized}) {
      const glm::dvec3 d = 2.5 * spec.axis;
      const double E = cylinderEnergy(pts, spec.origin + t * spec.axis, d, spec.radius, e);
      // Every residual is rounding against r^2 |d|^2.
      const double unit = spec.radius * spec.radius * glm::dot(d, d);
      EXPECT_LT(E, double(pts.size()) * std::pow(1e-12 * unit, 2)) << t;
      // ... while a 1% radius error is not.
      EXPECT_GT(cylinderEnergy(pts, spec.origin, d, 1.01 * spec.radius, e),
                double(pts.size()) * std::pow(1e-3 * unit, 2));
    }
}

// ---------------------------------------------------------------------------------------------
// Fitting.

class CylinderFitTest : public ::testing::TestWithParam<CylinderEnergy> {
 protected:
  CylinderFitOptions options() const {
    CylinderFitOptions o;
    o.energy = GetParam();
    return o;
  }
};

TEST_P(CylinderFitTest, RecoversA120DegreeNoisyArcFromStartsUpTo30DegreesOff) {
  ArcSpec spec;
  spec.origin = {12, 25, -40};
  spec.axis = glm::normalize(glm::dvec3(0.1, 1.0, -0.15));
  spec.front = {0, 0, 1};
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const glm::dvec3 e1 = orthogonalTo(spec.axis), e2 = glm::cross(spec.axis, e1);
  int starts = 0;
  for (double tilt : {10.0, 20.0, 30.0})
    for (double around : {0.0, 90.0, 135.0, 270.0}) {
      const glm::dvec3 tiltAxis = rotate(e1, spec.axis, rad(around));
      Cylinder start;
      start.axis = rotate(spec.axis, tiltAxis, rad(tilt));
      start.origin = spec.origin + 15.0 * e2 - 8.0 * e1 + 40.0 * spec.axis;
      start.radius = spec.radius * (around < 100 ? 0.8 : 1.25);
      Expected<CylinderFitSummary> fit = fitCylinder(pts, start, options());
      ASSERT_TRUE(fit) << fit.error().message;
      SCOPED_TRACE("tilt " + std::to_string(tilt) + " around " + std::to_string(around));
      EXPECT_TRUE(fit->usable) << (fit->warnings.empty() ? "" : fit->warnings[0]);
      EXPECT_FALSE(fit->badStart);
      EXPECT_TRUE(fit->converged) << fit->termination << ": " << fit->message;
      EXPECT_LT(lineAngleDeg(fit->cylinder.axis, spec.axis), 0.5);
      EXPECT_NEAR(fit->cylinder.radius, spec.radius, 0.005 * spec.radius);
      EXPECT_LT(distanceToAxis(spec.origin, fit->cylinder.origin, fit->cylinder.axis),
                0.01 * spec.radius);
      EXPECT_NEAR(glm::length(fit->cylinder.axis), 1.0, 1e-12);
      EXPECT_LT(fit->finalEnergy, fit->initialEnergy);
      EXPECT_NEAR(fit->axisTurnDeg, lineAngleDeg(start.axis, fit->cylinder.axis), 1e-9);
      ++starts;
    }
  EXPECT_EQ(starts, 12);
}

TEST_P(CylinderFitTest, AutomaticStartRecoversTheArc) {
  ArcSpec spec;
  spec.axis = glm::normalize(glm::dvec3(-0.2, 1.0, 0.1));
  spec.origin = {-5, 10, 3};
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  Expected<Cylinder> start = estimateInitialCylinder(pts);
  ASSERT_TRUE(start) << start.error().message;
  EXPECT_LT(lineAngleDeg(start->axis, spec.axis), 5.0);
  Expected<CylinderFitSummary> fit = fitCylinder(pts, options());
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_TRUE(fit->usable);
  EXPECT_LT(lineAngleDeg(fit->cylinder.axis, spec.axis), 0.5);
  EXPECT_NEAR(fit->cylinder.radius, spec.radius, 0.005 * spec.radius);
}

TEST(CylinderFit, AutomaticStartFindsTheAxisOfAShallowPatchWiderThanTall) {
  // 60 degrees of arc on a large cylinder, shorter along the axis than across: the largest
  // variance is across the axis, so "axis = direction of largest variance" would be wrong.
  ArcSpec spec;
  spec.noise = 0.002;
  spec.radius = 120.0;
  spec.arcDeg = 60.0;
  spec.height = 60.0;
  spec.axis = glm::normalize(glm::dvec3(0.3, 1.0, 0.0));
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  Expected<CylinderFitSummary> fit = fitCylinder(pts);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_TRUE(fit->usable);
  EXPECT_LT(lineAngleDeg(fit->cylinder.axis, spec.axis), 0.5);
  EXPECT_NEAR(fit->cylinder.radius, spec.radius, 0.01 * spec.radius);
}

TEST_P(CylinderFitTest, ReportedResidualsOriginAndEnergiesMatchIndependentComputation) {
  ArcSpec spec;
  spec.origin = {30, -20, 10};
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const Cylinder start{spec.origin + glm::dvec3(5, 0, 5), glm::dvec3(0.1, 1, 0.05), 70.0};
  Expected<CylinderFitSummary> fit = fitCylinder(pts, start, options());
  ASSERT_TRUE(fit) << fit.error().message;
  const Cylinder& c = fit->cylinder;
  double sum = 0.0, worst = 0.0;
  glm::dvec3 centroid(0.0);
  for (const glm::dvec3& p : pts) {
    const double e = std::abs(distanceToAxis(p, c.origin, c.axis) - c.radius);
    sum += e * e;
    worst = std::max(worst, e);
    centroid += p / double(pts.size());
  }
  EXPECT_NEAR(fit->rmsRadialResidual, std::sqrt(sum / pts.size()), 1e-9);
  EXPECT_NEAR(fit->maxRadialResidual, worst, 1e-9);
  // Noise of 0.5% of the radius: the RMS residual is about that.
  EXPECT_NEAR(fit->rmsRadialResidual, 0.005 * spec.radius, 0.1 * 0.005 * spec.radius);
  // Origin: the point of the axis nearest the centroid.
  EXPECT_NEAR(glm::dot(centroid - c.origin, c.axis), 0.0, 1e-9);
  // The energies are eq. 1 (or its normalised form) at the initial and final parameters.
  const double initialE =
      cylinderEnergy(pts, fit->initial.origin, fit->initial.axis, fit->initial.radius, GetParam());
  EXPECT_NEAR(fit->initialEnergy, initialE, 1e-9 * initialE);
  const double finalE = cylinderEnergy(pts, c.origin, fit->direction, c.radius, GetParam());
  EXPECT_NEAR(fit->finalEnergy, finalE, 1e-6 * finalE);
  EXPECT_EQ(fit->pointCount, pts.size());
  EXPECT_EQ(fit->fixedCoordinate, 1);  // y is the largest component of the start
  EXPECT_EQ(fit->direction.y, fit->fixedValue);
  EXPECT_NEAR(fit->fixedValue, glm::normalize(start.axis).y, 1e-15);
  EXPECT_GT(fit->iterations, 0);
  EXPECT_EQ(fit->termination, "CONVERGENCE");
  EXPECT_FALSE(fit->message.empty());
}

TEST_P(CylinderFitTest, ResultDoesNotDependOnWhereTheStartOriginIsAlongItsAxis) {
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.2, 1.0, -0.1));
  const glm::dvec3 base(4, 0, -6);
  Expected<CylinderFitSummary> ref = fitCylinder(pts, Cylinder{base, axis, 70.0}, options());
  ASSERT_TRUE(ref);
  for (double t : {-500.0, -60.0, 75.0, 1000.0}) {
    Expected<CylinderFitSummary> fit =
        fitCylinder(pts, Cylinder{base + t * axis, 3.0 * axis, 70.0}, options());
    ASSERT_TRUE(fit);
    EXPECT_LT(lineAngleDeg(fit->cylinder.axis, ref->cylinder.axis), 1e-7) << t;
    EXPECT_NEAR(fit->cylinder.radius, ref->cylinder.radius, 1e-7) << t;
    EXPECT_LT(glm::length(fit->cylinder.origin - ref->cylinder.origin), 1e-6) << t;
    EXPECT_LT(glm::length(fit->initial.origin - ref->initial.origin), 1e-9) << t;
  }
}

TEST_P(CylinderFitTest, FitIsInvariantToRotatingAndTranslatingTheInput) {
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const Cylinder start{glm::dvec3(5, 0, 10), glm::normalize(glm::dvec3(0.2, 1, 0.1)), 60.0};
  Expected<CylinderFitSummary> ref = fitCylinder(pts, start, options());
  ASSERT_TRUE(ref);
  struct Motion {
    glm::dvec3 axis;
    double angle;
    glm::dvec3 shift;
  };
  for (const Motion& m :
       {Motion{{1, 0, 0}, 0.7, {100, -50, 20}}, Motion{{0.3, 0.5, 0.8}, 2.1, {-300, 0, 1000}},
        Motion{{0, 0, 1}, 1.2, {0, 0, 0}}}) {
    auto move = [&](const glm::dvec3& p) { return rotate(p, m.axis, m.angle) + m.shift; };
    std::vector<glm::dvec3> moved;
    for (const glm::dvec3& p : pts) moved.push_back(move(p));
    const Cylinder movedStart{move(start.origin), rotate(start.axis, m.axis, m.angle),
                              start.radius};
    Expected<CylinderFitSummary> fit = fitCylinder(moved, movedStart, options());
    ASSERT_TRUE(fit);
    EXPECT_TRUE(fit->usable);
    const glm::dvec3 expectedAxis = rotate(ref->cylinder.axis, m.axis, m.angle);
    // The normalised energy is invariant exactly; the paper's energy carries a |d|^4 weight
    // that depends on which coordinate is fixed, a bias far below the noise (docs/cylinder.md).
    const bool exact = GetParam() == CylinderEnergy::Normalized;
    EXPECT_LT(lineAngleDeg(fit->cylinder.axis, expectedAxis), exact ? 1e-6 : 0.05);
    EXPECT_NEAR(fit->cylinder.radius, ref->cylinder.radius, exact ? 1e-6 : 0.01);
    EXPECT_LT(distanceToAxis(move(ref->cylinder.origin), fit->cylinder.origin, fit->cylinder.axis),
              exact ? 1e-5 : 0.05);
    EXPECT_NEAR(fit->rmsRadialResidual, ref->rmsRadialResidual, exact ? 1e-7 : 1e-3);
  }
}

TEST_P(CylinderFitTest, StartOrthogonalToTheAxisIsReportedAsABadStart) {
  ArcSpec spec;  // axis +Y, arc facing +Z
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  for (const glm::dvec3& axis :
       {glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::normalize(glm::dvec3(1, 0.05, 1))}) {
    Expected<CylinderFitSummary> fit =
        fitCylinder(pts, Cylinder{glm::dvec3(0.0), axis, spec.radius}, options());
    ASSERT_TRUE(fit) << fit.error().message;
    SCOPED_TRACE("start axis " + std::to_string(axis.x) + " " + std::to_string(axis.y) + " " +
                 std::to_string(axis.z));
    EXPECT_TRUE(fit->badStart);
    EXPECT_FALSE(fit->usable);
    ASSERT_FALSE(fit->warnings.empty());
    EXPECT_NE(fit->warnings[0].find("bad start"), std::string::npos) << fit->warnings[0];
  }
}

TEST_P(CylinderFitTest, FixingTheAnswersLargestCoordinateExtendsTheBasinTo50Degrees) {
  // Paper: the fixed coordinate must not be orthogonal to the answer. A start 50 degrees off
  // a vertical axis has its largest component across it, so Auto fixes the wrong coordinate
  // and the start is reported bad; fixing y (a face's axis is near vertical) converges.
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const Cylinder start{glm::dvec3(0, 0, -10), rotate(spec.axis, {0, 0, 1}, rad(50.0)), 70.0};
  CylinderFitOptions fixY = options();
  fixY.fixedCoordinate = FixedCoordinate::Y;
  Expected<CylinderFitSummary> good = fitCylinder(pts, start, fixY);
  ASSERT_TRUE(good);
  EXPECT_TRUE(good->usable) << (good->warnings.empty() ? "" : good->warnings[0]);
  EXPECT_LT(lineAngleDeg(good->cylinder.axis, spec.axis), 0.5);
  EXPECT_NEAR(good->cylinder.radius, spec.radius, 0.005 * spec.radius);
  Expected<CylinderFitSummary> bad = fitCylinder(pts, start, options());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->fixedCoordinate, 0);
  EXPECT_TRUE(bad->badStart);
  EXPECT_FALSE(bad->usable);
}

TEST_P(CylinderFitTest, ForcedFixedCoordinateThatIsNearZeroInTheStartIsAnError) {
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  CylinderFitOptions o = options();
  o.fixedCoordinate = FixedCoordinate::X;
  Expected<CylinderFitSummary> fit = fitCylinder(pts, Cylinder{{}, {0.01, 1, 0}, 80.0}, o);
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("x axis"), std::string::npos) << fit.error().message;
  o.fixedCoordinate = FixedCoordinate::Y;
  Expected<CylinderFitSummary> ok = fitCylinder(pts, Cylinder{{}, {0.01, 1, 0}, 80.0}, o);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->fixedCoordinate, 1);
  EXPECT_TRUE(ok->usable);
}

TEST_P(CylinderFitTest, ExactCylinderIsRecoveredToRounding) {
  ArcSpec spec;
  spec.noise = 0.0;
  spec.axis = glm::normalize(glm::dvec3(1, 2, 3));
  spec.origin = {1, 2, 3};
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const Cylinder start{spec.origin + glm::dvec3(3, -2, 0),
                       rotate(spec.axis, orthogonalTo(spec.axis), rad(15)), 90.0};
  Expected<CylinderFitSummary> fit = fitCylinder(pts, start, options());
  ASSERT_TRUE(fit);
  EXPECT_LT(lineAngleDeg(fit->cylinder.axis, spec.axis), 1e-6);
  EXPECT_NEAR(fit->cylinder.radius, spec.radius, 1e-7);
  EXPECT_LT(fit->rmsRadialResidual, 1e-7);
}

TEST_P(CylinderFitTest, ConjugateGradientAsInThePaperReachesTheSameCylinder) {
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  const Cylinder start{glm::dvec3(5, 0, 5), glm::normalize(glm::dvec3(0.15, 1, 0.1)), 75.0};
  CylinderFitOptions lm = options(), cg = options();
  cg.minimizer = CylinderMinimizer::ConjugateGradient;
  cg.maxIterations = 5000;
  Expected<CylinderFitSummary> a = fitCylinder(pts, start, lm);
  Expected<CylinderFitSummary> b = fitCylinder(pts, start, cg);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->usable) << (b->warnings.empty() ? "" : b->warnings[0]);
  EXPECT_LT(lineAngleDeg(a->cylinder.axis, b->cylinder.axis), 0.05);
  EXPECT_NEAR(a->cylinder.radius, b->cylinder.radius, 0.05);
  EXPECT_NEAR(b->finalEnergy, a->finalEnergy, 1e-3 * a->finalEnergy);
}

INSTANTIATE_TEST_SUITE_P(Energies, CylinderFitTest,
                         ::testing::Values(CylinderEnergy::Paper, CylinderEnergy::Normalized),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(CylinderFit, PaperEnergyBiasesTheAxisTowardTheFixedCoordinateAxisAsPredicted) {
  // Eq. 1 is |d|^4 sum (rho^2 - r^2)^2 with d_k fixed, so |d|^4 = Z0^4 / cos^4(phi) rewards
  // tilting the axis toward e_k. docs/cylinder.md estimates the tilt as
  // 2 tan(phi) sigma^2 / (<h^2> <sin^2 theta>); the normalised energy has no such term.
  const double tilt = rad(40.0), sigma = 1.6, arc = rad(120.0), height = 150.0;
  ArcSpec spec;
  spec.axis = {std::sin(tilt), std::cos(tilt), 0.0};
  spec.radius = 80.0;
  spec.noise = sigma / spec.radius;
  spec.count = 4000;
  spec.height = height;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  CylinderFitOptions paper, normalized;
  normalized.energy = CylinderEnergy::Normalized;
  const Cylinder start{glm::dvec3(0.0), spec.axis, spec.radius};
  Expected<CylinderFitSummary> a = fitCylinder(pts, start, paper);
  Expected<CylinderFitSummary> b = fitCylinder(pts, start, normalized);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  ASSERT_EQ(a->fixedCoordinate, 1);
  const glm::dvec3 ey(0, 1, 0);
  const double bias = lineAngleDeg(b->cylinder.axis, ey) - lineAngleDeg(a->cylinder.axis, ey);
  const double meanSin2 = 0.5 - std::sin(arc) / (2.0 * arc);
  const double predicted =
      deg(2.0 * std::tan(tilt) * sigma * sigma / (height * height / 12.0 * meanSin2));
  EXPECT_GT(bias, 0.0);
  EXPECT_NEAR(bias, predicted, 0.25 * predicted);
  EXPECT_LT(lineAngleDeg(b->cylinder.axis, spec.axis), 0.5 * predicted);
}

TEST(CylinderFit, FloatInputGivesTheSameCylinderAsDouble) {
  ArcSpec spec;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  std::vector<glm::vec3> fpts(pts.begin(), pts.end());
  Expected<CylinderFitSummary> d = fitCylinder(pts);
  Expected<CylinderFitSummary> f = fitCylinder(fpts);
  ASSERT_TRUE(d);
  ASSERT_TRUE(f);
  EXPECT_LT(lineAngleDeg(d->cylinder.axis, f->cylinder.axis), 1e-3);
  EXPECT_NEAR(d->cylinder.radius, f->cylinder.radius, 1e-3);
}

TEST(CylinderFit, DegenerateInputIsAnErrorNamingTheProblem) {
  auto expectError = [](const std::vector<glm::dvec3>& pts, const std::string& words) {
    Expected<CylinderFitSummary> fit = fitCylinder(pts, Cylinder{{}, {0, 1, 0}, 10.0});
    ASSERT_FALSE(fit) << words;
    EXPECT_NE(fit.error().message.find(words), std::string::npos) << fit.error().message;
    Expected<CylinderFitSummary> autoFit = fitCylinder(pts);
    ASSERT_FALSE(autoFit) << words;
    EXPECT_NE(autoFit.error().message.find(words), std::string::npos);
  };
  expectError({}, "at least 5 points");
  expectError({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}}, "at least 5 points");
  std::vector<glm::dvec3> line;
  for (int i = 0; i < 50; ++i)
    line.push_back(glm::dvec3(1, 2, 3) + double(i) * glm::dvec3(0.3, -1, 2));
  expectError(line, "one line");
  expectError(std::vector<glm::dvec3>(20, glm::dvec3(5, -4, 100)), "coincide");
  std::vector<glm::dvec3> nan = arcPoints(ArcSpec{});
  nan[17].y = std::numeric_limits<double>::quiet_NaN();
  expectError(nan, "point 17");
  nan[17].y = 0.0;
  nan[3].z = std::numeric_limits<double>::infinity();
  expectError(nan, "point 3");
}

TEST(CylinderFit, BadInitialCylinderOrOptionsAreErrors) {
  const std::vector<glm::dvec3> pts = arcPoints(ArcSpec{});
  auto message = [&](const Cylinder& c, const CylinderFitOptions& o = {}) {
    Expected<CylinderFitSummary> fit = fitCylinder(pts, c, o);
    return fit ? std::string() : fit.error().message;
  };
  EXPECT_NE(message({{}, {0, 0, 0}, 80}).find("axis is zero"), std::string::npos);
  EXPECT_NE(message({{}, {0, 1, 0}, 0}).find("radius"), std::string::npos);
  EXPECT_NE(message({{}, {0, 1, 0}, -3}).find("radius"), std::string::npos);
  EXPECT_NE(message({{NAN, 0, 0}, {0, 1, 0}, 80}).find("origin"), std::string::npos);
  EXPECT_NE(message({{}, {0, INFINITY, 0}, 80}).find("axis"), std::string::npos);
  CylinderFitOptions o;
  o.maxIterations = 0;
  EXPECT_NE(message({{}, {0, 1, 0}, 80}, o).find("maxIterations"), std::string::npos);
  o = {};
  o.functionTolerance = -1;
  EXPECT_NE(message({{}, {0, 1, 0}, 80}, o).find("functionTolerance"), std::string::npos);
  o = {};
  o.maxAngleToFixedAxisDeg = 90;
  EXPECT_NE(message({{}, {0, 1, 0}, 80}, o).find("maxAngleToFixedAxisDeg"), std::string::npos);
  o = {};
  o.numThreads = 0;
  EXPECT_FALSE(fitCylinder(pts, o));
  std::string why;
  EXPECT_TRUE(CylinderFitOptions{}.validate(&why)) << why;
}

std::vector<glm::dvec3> flatSquare() {
  std::vector<glm::dvec3> pts;
  std::mt19937 rng(2);
  std::normal_distribution<double> gauss(0.0, 0.01);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) pts.emplace_back(i * 3.0, j * 3.0, gauss(rng));
  return pts;
}

TEST(CylinderFit, NearPlanarPatchIsWarnedAbout) {
  Expected<CylinderFitSummary> fit = fitCylinder(flatSquare());
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_LT(fit->arcDeg, 20.0);
  bool warned = false;
  for (const std::string& w : fit->warnings) warned |= w.find("near-planar") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(CylinderFit, RadiusFarBeyondThePointsIsNotUsable) {
  // The paper's energy, started at a huge radius on flat points, stays there (a plane is the
  // limit of ever larger cylinders): the fit is good but the cylinder is nonsense.
  Expected<CylinderFitSummary> fit =
      fitCylinder(flatSquare(), Cylinder{{45, 45, -1e5}, {0, 1, 0}, 1e5});
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_GT(fit->cylinder.radius, 50.0 * 62.0);
  EXPECT_FALSE(fit->usable);
  ASSERT_FALSE(fit->warnings.empty());
  EXPECT_NE(fit->warnings[0].find("radius"), std::string::npos) << fit->warnings[0];
  EXPECT_NE(fit->warnings[0].find("nonsensical"), std::string::npos) << fit->warnings[0];
}

TEST(CylinderFit, ArcSpanIsTheAngleThePointsCoverAroundTheAxis) {
  for (double arc : {60.0, 120.0, 200.0}) {
    ArcSpec spec;
    spec.arcDeg = arc;
    spec.noise = 0.0;
    Expected<CylinderFitSummary> fit = fitCylinder(arcPoints(spec));
    ASSERT_TRUE(fit);
    EXPECT_NEAR(fit->arcDeg, arc, 0.02 * arc) << arc;  // sampled: the extremes fall just inside
    EXPECT_LE(fit->arcDeg, arc + 1e-6);
  }
}

TEST(CylinderFit, MultithreadedEvaluationGivesTheSameCylinder) {
  ArcSpec spec;
  spec.count = 5000;
  const std::vector<glm::dvec3> pts = arcPoints(spec);
  CylinderFitOptions two;
  two.numThreads = 2;
  Expected<CylinderFitSummary> a = fitCylinder(pts);
  Expected<CylinderFitSummary> b = fitCylinder(pts, two);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_LT(lineAngleDeg(a->cylinder.axis, b->cylinder.axis), 1e-8);
  EXPECT_NEAR(a->cylinder.radius, b->cylinder.radius, 1e-8);
}

TEST(CylinderEnergyNames, ParseAndPrintRoundTrip) {
  for (CylinderEnergy e : {CylinderEnergy::Paper, CylinderEnergy::Normalized}) {
    Expected<CylinderEnergy> back = parseCylinderEnergy(toString(e));
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, e);
  }
  EXPECT_FALSE(parseCylinderEnergy("geometric"));
}

// ---------------------------------------------------------------------------------------------
// The `mimic fit-cylinder` command.

using CommandRun = testing_cli::CliRun;

CommandRun runMimic(const std::string& args) {
  return testing_cli::runMimicSplit(args);
}

size_t lineCount(const std::string& s) {
  return size_t(std::count(s.begin(), s.end(), '\n'));
}

class FitCylinderCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("mimic_fit_cylinder_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    // A 120-degree, 150 mm tall patch of the cylinder r = 80 about the axis through (10, 0, -20)
    // along (0.1, 1, 0), facing +Z, written as OFF by hand (independent of Mimic's writers).
    const glm::dvec3 axis = glm::normalize(glm::dvec3(0.1, 1.0, 0.0));
    const glm::dvec3 front = glm::normalize(glm::dvec3(0, 0, 1) - axis.z * axis);
    const glm::dvec3 side = glm::cross(axis, front);
    const int nu = 40, nv = 30;
    std::ofstream off(mesh());
    off << "OFF\n" << (nu + 1) * (nv + 1) << " " << 2 * nu * nv << " 0\n";
    off.precision(17);
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        const double th = rad(-60.0 + 120.0 * i / nu), h = -75.0 + 150.0 * j / nv;
        const glm::dvec3 p =
            glm::dvec3(10, 0, -20) + h * axis + 80.0 * (std::cos(th) * front + std::sin(th) * side);
        off << p.x << " " << p.y << " " << p.z << "\n";
      }
    auto id = [&](int i, int j) { return j * (nu + 1) + i; };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        off << "3 " << id(i, j) << " " << id(i + 1, j) << " " << id(i + 1, j + 1) << "\n";
        off << "3 " << id(i, j) << " " << id(i + 1, j + 1) << " " << id(i, j + 1) << "\n";
      }
    axis_ = axis;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string mesh() const { return (dir_ / "patch.off").string(); }

  std::filesystem::path dir_;
  glm::dvec3 axis_;
};

TEST_F(FitCylinderCommand, PrintsTheFittedCylinder) {
  const CommandRun text = runMimic("fit-cylinder " + mesh());
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_TRUE(text.err.empty()) << text.err;
  for (const char* field : {"origin:", "axis:", "radius: 80", "residual: rms", "termination:"})
    EXPECT_NE(text.out.find(field), std::string::npos) << field << "\n" << text.out;

  const CommandRun json = runMimic("fit-cylinder " + mesh() + " --json");
  ASSERT_EQ(json.code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_NEAR(j["radius"].get<double>(), 80.0, 1e-4);
  const glm::dvec3 axis(j["axis"][0].get<double>(), j["axis"][1].get<double>(),
                        j["axis"][2].get<double>());
  EXPECT_LT(lineAngleDeg(axis, axis_), 1e-3);
  const glm::dvec3 origin(j["origin"][0].get<double>(), j["origin"][1].get<double>(),
                          j["origin"][2].get<double>());
  EXPECT_LT(distanceToAxis(glm::dvec3(10, 0, -20), origin, axis), 1e-3);
  EXPECT_LT(j["rms_residual"].get<double>(), 1e-4);  // float vertices
  EXPECT_GE(j["max_residual"].get<double>(), j["rms_residual"].get<double>());
  EXPECT_EQ(j["termination"], "CONVERGENCE");
  EXPECT_EQ(j["energy"], "paper");
  EXPECT_EQ(j["points"], 41 * 31);
  EXPECT_TRUE(j["usable"].get<bool>());
  EXPECT_GT(j["iterations"].get<int>(), 0);
}

TEST_F(FitCylinderCommand, UsesTheGivenStartAndEnergy) {
  const CommandRun run =
      runMimic("fit-cylinder " + mesh() + " --init=0,0,0,0.3,1,0.2,60 --energy normalized --json");
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["energy"], "normalized");
  EXPECT_EQ(j["initial"]["radius"], 60.0);
  EXPECT_EQ(j["fixed_coordinate"], "y");
  EXPECT_NEAR(j["radius"].get<double>(), 80.0, 1e-4);
}

TEST_F(FitCylinderCommand, OrthogonalStartFailsNamingTheBadStart) {
  const CommandRun run = runMimic("fit-cylinder " + mesh() + " --init 0,0,0,1,0,0,80");
  EXPECT_EQ(run.code, 1);
  EXPECT_EQ(lineCount(run.err), 1u) << run.err;
  EXPECT_NE(run.err.find("bad start"), std::string::npos) << run.err;
  // Forcing the x coordinate of a start along y: refused before solving.
  const CommandRun forced = runMimic("fit-cylinder " + mesh() + " --init 0,0,0,0,1,0,80 --fixed x");
  EXPECT_EQ(forced.code, 1);
  EXPECT_NE(forced.err.find("held fixed"), std::string::npos) << forced.err;
  // A start 50 degrees off, rescued by fixing y.
  const CommandRun rescued =
      runMimic("fit-cylinder " + mesh() + " --init 0,0,0,0.766,0.643,0,70 --fixed y --json");
  ASSERT_EQ(rescued.code, 0) << rescued.err;
  EXPECT_NEAR(nlohmann::json::parse(rescued.out)["radius"].get<double>(), 80.0, 1e-3);
}

TEST_F(FitCylinderCommand, BadMeshOrBadInitFailsWithOneLine) {
  struct Case {
    std::string args, words;
  };
  for (const Case& c : {Case{"fit-cylinder " + (dir_ / "missing.off").string(), "missing.off"},
                        Case{"fit-cylinder " + mesh() + " --init 1,2,3", "expected 7"},
                        Case{"fit-cylinder " + mesh() + " --init 0,0,0,0,1,0,abc", "'abc'"},
                        Case{"fit-cylinder " + mesh() + " --init 0,0,0,0,1,0,-5", "radius"},
                        Case{"fit-cylinder " + mesh() + " --init 0,0,0,0,0,0,80", "axis is zero"},
                        Case{"fit-cylinder " + mesh() + " --init 0,0,0,0,1,0,nan", "'nan'"}}) {
    const CommandRun run = runMimic(c.args);
    EXPECT_EQ(run.code, 1) << c.args;
    EXPECT_EQ(lineCount(run.err), 1u) << run.err;
    EXPECT_NE(run.err.find(c.words), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("mimic fit-cylinder: "), std::string::npos) << run.err;
  }
  // Too few distinct points to fit: a single triangle.
  std::ofstream((dir_ / "tri.off").string()) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const CommandRun tiny = runMimic("fit-cylinder " + (dir_ / "tri.off").string());
  EXPECT_EQ(tiny.code, 1);
  EXPECT_NE(tiny.err.find("at least 5 points"), std::string::npos) << tiny.err;
}

TEST_F(FitCylinderCommand, UsageErrorsExitWithTwo) {
  EXPECT_EQ(runMimic("fit-cylinder").code, 2);
  EXPECT_EQ(runMimic("fit-cylinder " + mesh() + " --energy geometric").code, 2);
  EXPECT_EQ(runMimic("fit-cylinder " + mesh() + " --max-iterations 0").code, 2);
  EXPECT_EQ(runMimic("fit-cylinder " + mesh() + " --bogus").code, 2);
  EXPECT_EQ(runMimic("fit-cylinder " + mesh() + " --fixed w").code, 2);
}

}  // namespace
}  // namespace mimic
