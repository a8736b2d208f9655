// Tests for the cylindrical flattening: the chart's definition and seam convention, the exact
// inverse, and the distortion report against closed forms (chord versus arc on a cylinder mesh,
// Lambert's equal-area projection for a sphere cap).
#include "mimic/geometry/cylindrical_flattening.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace mimic {
namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double degrees) {
  return degrees * kPi / 180.0;
}

// Mimic's frame: axis +Y, the face looks toward +Z, the subject's left is +X.
const Cylinder kUpright{{0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 80.0};

CylinderChart uprightChart() {
  Expected<CylinderChart> chart = makeCylinderChart(kUpright, {0, 0, 1});
  EXPECT_TRUE(chart);
  return *chart;
}

// Grid of vertices at (theta_i, h_j) through `place`, triangulated counter-clockwise as seen
// from outside (theta toward +X, h up), so the chart keeps the orientation.
template <class Place>
TriMesh gridMesh(int nu, int nv, double u0, double u1, double v0, double v1, Place place) {
  TriMesh mesh;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i)
      mesh.positions.push_back(glm::vec3(place(u0 + (u1 - u0) * i / nu, v0 + (v1 - v0) * j / nv)));
  auto id = [&](int i, int j) { return uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

glm::dvec3 onUpright(double theta, double h, double radius = 80.0) {
  return {radius * std::sin(theta), h, radius * std::cos(theta)};
}

TEST(CylindricalFlattening, ChartCoordinatesFollowTheDefinitionInMimicsFrame) {
  const CylinderChart chart = uprightChart();
  EXPECT_NEAR(glm::length(chart.side - glm::dvec3(1, 0, 0)), 0.0, 1e-15);  // side is +X
  for (double theta : {-2.5, -1.0, 0.0, 0.3, 1.7, 3.0})
    for (double h : {-40.0, 0.0, 25.0})
      for (double off : {-30.0, 0.0, 12.0}) {
        const CylinderCoordinates c = flattenPoint(chart, onUpright(theta, h, 80.0 + off));
        EXPECT_NEAR(c.s, 80.0 * theta, 1e-11);
        EXPECT_NEAR(c.h, h, 1e-12);
        EXPECT_NEAR(c.radialOffset, off, 1e-12);
        EXPECT_NEAR(chartAngle(chart, onUpright(theta, h)), theta, 1e-14);
      }
  // The subject's left (+X) is to the right of the chart's middle, as in a front view.
  EXPECT_GT(flattenPoint(chart, {50, 0, 50}).s, 0.0);
  EXPECT_LT(flattenPoint(chart, {-50, 0, 50}).s, 0.0);
}

TEST(CylindricalFlattening, RoundTripIsExactOnAndOffTheCylinderForAnyFrame) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int frame = 0; frame < 5; ++frame) {
    const Cylinder cyl{{u(rng) * 100, u(rng) * 100, u(rng) * 100},
                       {u(rng), u(rng), u(rng) + 1.5},
                       40.0 + 30.0 * std::abs(u(rng))};
    Expected<CylinderChart> chart = makeCylinderChart(cyl, {u(rng), 1.0, u(rng)});
    ASSERT_TRUE(chart) << chart.error().message;
    EXPECT_NEAR(glm::dot(chart->front, chart->cylinder.axis), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(chart->front), 1.0, 1e-15);
    for (int i = 0; i < 200; ++i) {
      // On, inside and outside the cylinder, near the axis and far from it.
      const double radial = cyl.radius * (i % 4 == 0 ? 1.0 : 2.0 * std::abs(u(rng)));
      const glm::dvec3 p =
          unflattenPoint(*chart, {cyl.radius * kPi * u(rng), 60 * u(rng), radial - cyl.radius});
      const glm::dvec3 back = unflattenPoint(*chart, flattenPoint(*chart, p));
      EXPECT_LT(glm::length(back - p), 1e-12 * (glm::length(p) + cyl.radius)) << i;
    }
    // And chart -> 3D -> chart, away from the seam and the axis.
    for (int i = 0; i < 100; ++i) {
      const CylinderCoordinates c{0.999 * cyl.radius * kPi * u(rng), 80.0 * u(rng),
                                  cyl.radius * 0.9 * u(rng)};
      const CylinderCoordinates b = flattenPoint(*chart, unflattenPoint(*chart, c));
      EXPECT_NEAR(b.s, c.s, 1e-10);
      EXPECT_NEAR(b.h, c.h, 1e-10);
      EXPECT_NEAR(b.radialOffset, c.radialOffset, 1e-10);
    }
    // A point on the axis: theta 0, offset -r, and still a round trip.
    const glm::dvec3 onAxis = cyl.origin + 7.0 * glm::normalize(cyl.axis);
    const CylinderCoordinates c = flattenPoint(*chart, onAxis);
    EXPECT_NEAR(c.radialOffset, -cyl.radius, 1e-12);
    EXPECT_LT(glm::length(unflattenPoint(*chart, c) - onAxis), 1e-12);
  }
}

TEST(CylindricalFlattening, SeamIsOppositeTheFace) {
  for (const glm::dvec3& facing :
       {glm::dvec3(0, 0, 1), glm::normalize(glm::dvec3(1, 0, 1)), glm::dvec3(-1, 0, 0)}) {
    // A face-like patch: 140 degrees of arc around +Y centred on `facing`.
    const glm::dvec3 side = glm::cross(glm::dvec3(0, 1, 0), facing);
    std::vector<glm::dvec3> face;
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 500; ++i) {
      const double th = rad(140.0) * u(rng);
      face.push_back(glm::dvec3(0, 100 * u(rng), 0) +
                     (80.0 + 5 * u(rng)) * (std::cos(th) * facing + std::sin(th) * side));
    }
    Expected<CylinderChart> chart = makeCylinderChartFacing(kUpright, face);
    ASSERT_TRUE(chart) << chart.error().message;
    EXPECT_GT(glm::dot(chart->front, facing), std::cos(rad(3.0)));
    // The face keeps well inside the chart, and the point behind the head is on the seam.
    for (const glm::dvec3& p : face) EXPECT_LT(std::abs(chartAngle(*chart, p)), rad(75.0));
    const CylinderCoordinates back = flattenPoint(*chart, -80.0 * chart->front);
    EXPECT_NEAR(std::abs(back.s), kPi * 80.0, 1e-9);
  }
}

TEST(CylindricalFlattening, CylinderMeshFlattensIsometricallyUpToTheChordOfEachTriangle) {
  // A triangle with an edge along the axis (height H) and a chord across it (angle D) has area
  // H * 2r sin(D/2) / 2 in 3D and H * r D / 2 in the chart: the only distortion is the chord's
  // stretch to its arc, (D/2) / sin(D/2), which vanishes as the mesh is refined.
  const CylinderChart chart = uprightChart();
  double previous = HUGE_VAL;
  for (int n : {8, 16, 32, 64}) {
    const double span = rad(120.0), D = span / n, H = 150.0 / n;
    const TriMesh mesh = gridMesh(n, n, -span / 2, span / 2, -75.0, 75.0,
                                  [](double t, double h) { return onUpright(t, h); });
    Expected<FlattenedMesh> flat = flattenMesh(mesh, chart);
    ASSERT_TRUE(flat) << flat.error().message;
    EXPECT_TRUE(flat->seamTriangles.empty());
    Expected<DistortionReport> report = measureDistortion(mesh, *flat);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_EQ(report->measured, mesh.triangleCount());
    EXPECT_EQ(report->flipped, 0u);
    const double stretch = (D / 2) / std::sin(D / 2);
    const double chord = 2.0 * 80.0 * std::sin(D / 2), arc = 80.0 * D;
    const double angleError = std::abs(std::atan(H / chord) - std::atan(H / arc));
    // glm::vec3 positions: float rounding limits the agreement.
    for (const TriangleDistortion& t : report->triangles) {
      ASSERT_TRUE(t.measured);
      EXPECT_NEAR(t.logAreaRatio, std::log(stretch), 2e-5);
      EXPECT_NEAR(t.conformal, stretch, 2e-5);
      EXPECT_NEAR(t.maxAngleError, angleError, 2e-5);
    }
    EXPECT_NEAR(report->meanLogAreaRatio, std::log(stretch), 2e-6);
    EXPECT_NEAR(report->rmsLogAreaRatio, std::log(stretch), 2e-6);
    EXPECT_NEAR(report->meanAngleError, 2.0 * angleError / 3.0, 2e-6);  // the right angle keeps
    EXPECT_LE(report->minLogAreaRatio, report->maxLogAreaRatio);
    // Second order: halving the triangles quarters the distortion.
    if (std::isfinite(previous)) {
      EXPECT_NEAR(previous / report->meanLogAreaRatio, 4.0, 0.1);
    }
    previous = report->meanLogAreaRatio;
    EXPECT_LT(report->maxConformal - 1.0, D * D / 24.0 + 2e-5);
  }
}

struct CapFlattening {
  TriMesh mesh;
  FlattenedMesh flat;
  DistortionReport report;
};

CapFlattening flattenSphereCap(double R, double half, int n) {
  CapFlattening cap;
  cap.mesh = gridMesh(n, n, -half, half, -half, half, [&](double lon, double lat) {
    return glm::dvec3(R * std::cos(lat) * std::sin(lon), R * std::sin(lat),
                      R * std::cos(lat) * std::cos(lon));
  });
  Expected<CylinderChart> chart = makeCylinderChartFacing(
      Cylinder{{0, 0, 0}, {0, 1, 0}, R}, std::vector<glm::vec3>(cap.mesh.positions));
  EXPECT_TRUE(chart);
  EXPECT_GT(chart->front.z, 1.0 - 1e-12);
  Expected<FlattenedMesh> flat = flattenMesh(cap.mesh, *chart);
  EXPECT_TRUE(flat);
  cap.flat = *flat;
  Expected<DistortionReport> report = measureDistortion(cap.mesh, cap.flat);
  EXPECT_TRUE(report);
  cap.report = *report;
  return cap;
}

double totalArea2d(const CapFlattening& cap) {
  double a = 0.0;
  for (const auto& t : cap.mesh.triangles) {
    const glm::dvec2 u = cap.flat.positions[t[1]] - cap.flat.positions[t[0]];
    const glm::dvec2 v = cap.flat.positions[t[2]] - cap.flat.positions[t[0]];
    a += 0.5 * std::abs(u.x * v.y - u.y * v.x);
  }
  return a;
}

double totalArea3d(const TriMesh& mesh) {
  double a = 0.0;
  for (const auto& t : mesh.triangles)
    a += 0.5 * glm::length(glm::cross(glm::dvec3(mesh.positions[t[1]] - mesh.positions[t[0]]),
                                      glm::dvec3(mesh.positions[t[2]] - mesh.positions[t[0]])));
  return a;
}

TEST(CylindricalFlattening, SphereCapDistortionIsLambertsEqualAreaProjection) {
  // A sphere of radius R about the axis, flattened on the cylinder of radius R: (s, h) =
  // (R lon, R sin lat) is Lambert's cylindrical equal-area map. Areas keep; the map stretches
  // by 1/cos(lat) along parallels and cos(lat) along meridians, so sigma1/sigma2 = 1/cos^2(lat).
  const double R = 80.0, half = rad(40.0);
  const CapFlattening cap = flattenSphereCap(R, half, 60);
  const DistortionReport& report = cap.report;
  EXPECT_EQ(report.measured, cap.mesh.triangleCount());
  EXPECT_EQ(report.flipped, 0u);
  double worstConformalError = 0.0;
  for (size_t f = 0; f < cap.mesh.triangleCount(); ++f) {
    const auto& t = cap.mesh.triangles[f];
    const glm::dvec3 c =
        (glm::dvec3(cap.mesh.positions[t[0]]) + glm::dvec3(cap.mesh.positions[t[1]]) +
         glm::dvec3(cap.mesh.positions[t[2]])) /
        3.0;
    const double lat = std::asin(c.y / glm::length(c));
    const double expected = 1.0 / (std::cos(lat) * std::cos(lat));
    worstConformalError =
        std::max(worstConformalError, std::abs(report.triangles[f].conformal - expected));
  }
  EXPECT_LT(worstConformalError, 0.01);
  EXPECT_NEAR(report.maxConformal, 1.0 / std::pow(std::cos(half), 2), 0.03);
  // Triangles are uniform in latitude: the mean of sec^2 over [-half, half] is tan(half)/half.
  EXPECT_NEAR(report.meanConformal, std::tan(half) / half, 1e-3);
  EXPECT_GT(report.maxAngleError, rad(10.0));  // large at the cap's top and bottom
  // Equal area: the total area keeps to second order in the triangle size; per triangle the
  // secant map's determinant errs to first order (J varies across a triangle) and shrinks so.
  EXPECT_NEAR(totalArea2d(cap) / totalArea3d(cap.mesh), 1.0, 2e-4);
  EXPECT_LT(report.rmsLogAreaRatio, 0.01);
  const CapFlattening finer = flattenSphereCap(R, half, 120);
  EXPECT_NEAR(report.rmsLogAreaRatio / finer.report.rmsLogAreaRatio, 2.0, 0.1);
  EXPECT_NEAR((totalArea2d(cap) / totalArea3d(cap.mesh) - 1.0) /
                  (totalArea2d(finer) / totalArea3d(finer.mesh) - 1.0),
              4.0, 0.3);
}

TEST(CylindricalFlattening, TrianglesAcrossTheSeamAreFlaggedAndLeftOut) {
  // A whole tube: one column of triangles joins theta = +pi to theta = -pi.
  const int nu = 24, nv = 4;
  TriMesh tube;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i)
      tube.positions.push_back(glm::vec3(onUpright(2 * kPi * (i + 0.5) / nu, 10.0 * j)));
  auto id = [&](int i, int j) { return uint32_t(j * nu + (i % nu)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      tube.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tube.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  Expected<FlattenedMesh> flat = flattenMesh(tube, uprightChart());
  ASSERT_TRUE(flat);
  EXPECT_EQ(flat->seamTriangles.size(), size_t(2 * nv));
  Expected<DistortionReport> report = measureDistortion(tube, *flat);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->seamCrossing, size_t(2 * nv));
  EXPECT_EQ(report->measured, tube.triangleCount() - 2 * nv);
  EXPECT_EQ(report->flipped, 0u);
  for (uint32_t f : flat->seamTriangles) EXPECT_FALSE(report->triangles[f].measured);
  // The points surround the axis evenly: no face direction to take.
  Expected<CylinderChart> facing =
      makeCylinderChartFacing(kUpright, std::vector<glm::vec3>(tube.positions));
  ASSERT_FALSE(facing);
  EXPECT_NE(facing.error().message.find("front direction"), std::string::npos);
}

TEST(CylindricalFlattening, ReversedTrianglesAreReportedFlippedAndDegenerateOnesCounted) {
  TriMesh mesh =
      gridMesh(4, 4, -0.5, 0.5, -20.0, 20.0, [](double t, double h) { return onUpright(t, h); });
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  // A sliver with all three corners on one ruling line: zero area.
  mesh.positions.push_back(glm::vec3(onUpright(0.1, 0.0)));
  mesh.positions.push_back(glm::vec3(onUpright(0.1, 5.0)));
  mesh.positions.push_back(glm::vec3(onUpright(0.1, 9.0)));
  const uint32_t k = uint32_t(mesh.positions.size());
  mesh.triangles.push_back({k - 3, k - 2, k - 1});
  Expected<FlattenedMesh> flat = flattenMesh(mesh, uprightChart());
  ASSERT_TRUE(flat);
  Expected<DistortionReport> report = measureDistortion(mesh, *flat);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->flipped, report->measured);
  EXPECT_EQ(report->measured, mesh.triangleCount() - 1);
  EXPECT_EQ(report->degenerate, 1u);
  EXPECT_FALSE(report->triangles.back().measured);
}

TEST(CylindricalFlattening, BadInputIsAnError) {
  EXPECT_FALSE(makeCylinderChart(Cylinder{{}, {0, 1, 0}, 0.0}, {0, 0, 1}));
  EXPECT_FALSE(makeCylinderChart(Cylinder{{}, {0, 0, 0}, 5.0}, {0, 0, 1}));
  Expected<CylinderChart> parallel = makeCylinderChart(kUpright, {0, 3, 0});
  ASSERT_FALSE(parallel);
  EXPECT_NE(parallel.error().message.find("parallel"), std::string::npos);
  EXPECT_FALSE(makeCylinderChart(kUpright, {NAN, 0, 1}));
  EXPECT_FALSE(makeCylinderChart(kUpright, {0, 0, 0}));
  EXPECT_FALSE(makeCylinderChartFacing(kUpright, std::vector<glm::dvec3>{}));
  Expected<CylinderChart> onAxis =
      makeCylinderChartFacing(kUpright, std::vector<glm::dvec3>{{0, 1, 0}, {0, 5, 0}});
  ASSERT_FALSE(onAxis);
  EXPECT_NE(onAxis.error().message.find("axis"), std::string::npos);
  Expected<CylinderChart> nan =
      makeCylinderChartFacing(kUpright, std::vector<glm::dvec3>{{0, 1, 80}, {0, NAN, 80}});
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("point 1"), std::string::npos);

  TriMesh bad;
  bad.positions = {{0, 0, 80}, {1, 0, 80}, {0, 1, 80}};
  bad.triangles = {{0, 1, 7}};
  EXPECT_FALSE(flattenMesh(bad, uprightChart()));
  bad.triangles = {{0, 1, 2}};
  Expected<FlattenedMesh> flat = flattenMesh(bad, uprightChart());
  ASSERT_TRUE(flat);
  flat->positions.pop_back();
  Expected<DistortionReport> mismatch = measureDistortion(bad, *flat);
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("vertices"), std::string::npos);
}

TEST(CylindricalFlattening, FrontIsProjectedOntoThePlaneOrthogonalToTheAxis) {
  Expected<CylinderChart> chart = makeCylinderChart(kUpright, {0, 5, 2});
  ASSERT_TRUE(chart);
  EXPECT_NEAR(glm::length(chart->front - glm::dvec3(0, 0, 1)), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(chart->side, chart->front), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(glm::cross(chart->front, chart->side), chart->cylinder.axis), 1.0, 1e-15);
}

}  // namespace
}  // namespace mimic
