#include "mimic/geometry/cylindrical_flattening.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/geometric.hpp>

namespace mimic {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool isFinite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string vecStr(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return buf;
}

// Corner angle at a between b and c, robust near 0 and pi.
double cornerAngle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 u = b - a, v = c - a;
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}
double cornerAngle(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  const glm::dvec2 u = b - a, v = c - a;
  return std::atan2(std::abs(u.x * v.y - u.y * v.x), glm::dot(u, v));
}

// Singular values of [[a, b], [c, d]] in closed form (sigma1 >= sigma2 >= 0).
void singularValues2x2(double a, double b, double c, double d, double* s1, double* s2) {
  const double e = 0.5 * (a + d), f = 0.5 * (a - d), g = 0.5 * (c + b), h = 0.5 * (c - b);
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  *s1 = q + r;
  *s2 = std::abs(q - r);
}

// Distortion of the map taking triangle (p0, p1, p2) to (q0, q1, q2).
TriangleDistortion triangleDistortion(const glm::dvec3& p0, const glm::dvec3& p1,
                                      const glm::dvec3& p2, const glm::dvec2& q0,
                                      const glm::dvec2& q1, const glm::dvec2& q2) {
  TriangleDistortion t;
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
  const glm::dvec3 n = glm::cross(e1, e2);
  const double twiceArea3 = glm::length(n);
  const double scale = glm::dot(e1, e1) + glm::dot(e2, e2);
  if (!(twiceArea3 > 1e-12 * scale)) return t;
  // The triangle in its own plane: P1 = (|e1|, 0), P2 = (x2, y2) with y2 > 0.
  const glm::dvec3 u = glm::normalize(e1);
  const glm::dvec3 v = glm::cross(n / twiceArea3, u);
  const double x1 = glm::length(e1), x2 = glm::dot(e2, u), y2 = glm::dot(e2, v);
  // J maps the local frame to the chart: J [P1 P2] = [Q1 Q2], so J = [Q1 Q2] [P1 P2]^-1.
  const glm::dvec2 f1 = q1 - q0, f2 = q2 - q0;
  const double det = x1 * y2;  // of [P1 P2] = [[x1, x2], [0, y2]]
  const double ja = f1.x / x1, jb = (f2.x - ja * x2) / y2;
  const double jc = f1.y / x1, jd = (f2.y - jc * x2) / y2;
  const double jdet = ja * jd - jb * jc;  // signed area ratio
  const double twiceArea2 = std::abs(f1.x * f2.y - f1.y * f2.x);
  if (!(twiceArea2 > 1e-12 * (glm::dot(f1, f1) + glm::dot(f2, f2))) || !(det > 0.0)) return t;
  double s1, s2;
  singularValues2x2(ja, jb, jc, jd, &s1, &s2);
  t.measured = true;
  t.flipped = jdet < 0.0;
  t.logAreaRatio = std::log(twiceArea2 / twiceArea3);
  t.conformal = s1 / s2;
  const double errs[3] = {std::abs(cornerAngle(q0, q1, q2) - cornerAngle(p0, p1, p2)),
                          std::abs(cornerAngle(q1, q2, q0) - cornerAngle(p1, p2, p0)),
                          std::abs(cornerAngle(q2, q0, q1) - cornerAngle(p2, p0, p1))};
  t.maxAngleError = std::max({errs[0], errs[1], errs[2]});
  t.meanAngleError = (errs[0] + errs[1] + errs[2]) / 3.0;
  return t;
}

}  // namespace

Expected<CylinderChart> makeCylinderChart(const Cylinder& cylinder, const glm::dvec3& front) {
  if (Status st = checkCylinder(cylinder, "cylinder"); !st) return st.error();
  if (!isFinite(front)) return Error{"front direction " + vecStr(front) + " is not finite"};
  const glm::dvec3 a = glm::normalize(cylinder.axis);
  const glm::dvec3 f = front - glm::dot(front, a) * a;
  const double len = glm::length(front);
  if (!(len > 0.0) || !(glm::length(f) > 1e-6 * len))
    return Error{"front direction " + vecStr(front) + " is zero or parallel to the axis " +
                 vecStr(a)};
  CylinderChart chart;
  chart.cylinder = {cylinder.origin, a, cylinder.radius};
  chart.front = glm::normalize(f);
  chart.side = glm::normalize(glm::cross(a, chart.front));
  return chart;
}

Expected<CylinderChart> makeCylinderChartFacing(const Cylinder& cylinder,
                                                const std::vector<glm::dvec3>& points) {
  if (Status st = checkCylinder(cylinder, "cylinder"); !st) return st.error();
  if (points.empty()) return Error{"no points to face: give a front direction"};
  const glm::dvec3 a = glm::normalize(cylinder.axis);
  glm::dvec3 sum(0.0);
  size_t counted = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!isFinite(points[i]))
      return Error{"point " + std::to_string(i) + " has a non-finite coordinate"};
    const glm::dvec3 rel = points[i] - cylinder.origin;
    const glm::dvec3 q = rel - glm::dot(rel, a) * a;
    const double len = glm::length(q);
    if (len > 1e-12 * cylinder.radius) {
      sum += q / len;
      ++counted;
    }
  }
  if (counted == 0) return Error{"all points lie on the cylinder's axis: give a front direction"};
  const glm::dvec3 mean = sum / double(counted);
  if (glm::length(mean) < 1e-3)
    return Error{
        "the points' radial directions cancel out (they surround the axis evenly): "
        "give a front direction"};
  return makeCylinderChart(cylinder, mean);
}

Expected<CylinderChart> makeCylinderChartFacing(const Cylinder& cylinder,
                                                const std::vector<glm::vec3>& points) {
  return makeCylinderChartFacing(cylinder, std::vector<glm::dvec3>(points.begin(), points.end()));
}

double chartAngle(const CylinderChart& chart, const glm::dvec3& p) {
  const glm::dvec3 rel = p - chart.cylinder.origin;
  return std::atan2(glm::dot(rel, chart.side), glm::dot(rel, chart.front));
}

CylinderCoordinates flattenPoint(const CylinderChart& chart, const glm::dvec3& p) {
  const glm::dvec3 rel = p - chart.cylinder.origin;
  // The radial vector's components; the axial part of rel drops out of both dot products.
  const double x = glm::dot(rel, chart.front), y = glm::dot(rel, chart.side);
  CylinderCoordinates c;
  c.h = glm::dot(rel, chart.cylinder.axis);
  c.s = chart.cylinder.radius * std::atan2(y, x);
  c.radialOffset = std::hypot(x, y) - chart.cylinder.radius;
  return c;
}

glm::dvec3 unflattenPoint(const CylinderChart& chart, const CylinderCoordinates& c) {
  const double theta = c.s / chart.cylinder.radius;
  const double rho = chart.cylinder.radius + c.radialOffset;
  return chart.cylinder.origin + c.h * chart.cylinder.axis +
         rho * (std::cos(theta) * chart.front + std::sin(theta) * chart.side);
}

Expected<FlattenedMesh> flattenMesh(const TriMesh& mesh, const CylinderChart& chart) {
  MeshCheckOptions check;
  check.requireManifold = false;
  if (Status st = checkMesh(mesh, check); !st) return st.error();
  if (Status st = checkCylinder(chart.cylinder, "chart cylinder"); !st) return st.error();
  FlattenedMesh flat;
  flat.positions.reserve(mesh.vertexCount());
  flat.radialOffsets.reserve(mesh.vertexCount());
  std::vector<double> theta(mesh.vertexCount());
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    const CylinderCoordinates c = flattenPoint(chart, glm::dvec3(mesh.positions[i]));
    flat.positions.emplace_back(c.s, c.h);
    flat.radialOffsets.push_back(c.radialOffset);
    theta[i] = c.s / chart.cylinder.radius;
  }
  for (size_t f = 0; f < mesh.triangleCount(); ++f) {
    const auto& t = mesh.triangles[f];
    const double lo = std::min({theta[t[0]], theta[t[1]], theta[t[2]]});
    const double hi = std::max({theta[t[0]], theta[t[1]], theta[t[2]]});
    if (hi - lo > kPi) flat.seamTriangles.push_back(uint32_t(f));
  }
  return flat;
}

Expected<DistortionReport> measureDistortion(const TriMesh& mesh, const FlattenedMesh& flat) {
  MeshCheckOptions check;
  check.requireManifold = false;
  if (Status st = checkMesh(mesh, check); !st) return st.error();
  if (flat.positions.size() != mesh.vertexCount())
    return Error{"the flattened mesh has " + std::to_string(flat.positions.size()) +
                 " vertices, the mesh " + std::to_string(mesh.vertexCount())};
  DistortionReport report;
  report.triangles.resize(mesh.triangleCount());
  std::vector<bool> seam(mesh.triangleCount(), false);
  for (uint32_t f : flat.seamTriangles)
    if (f < seam.size()) seam[f] = true;

  double sumLog = 0.0, sumLog2 = 0.0, sumAngle = 0.0, sumConformal = 0.0;
  report.minLogAreaRatio = HUGE_VAL;
  report.maxLogAreaRatio = -HUGE_VAL;
  for (size_t f = 0; f < mesh.triangleCount(); ++f) {
    if (seam[f]) {
      ++report.seamCrossing;
      continue;
    }
    const auto& t = mesh.triangles[f];
    const TriangleDistortion d =
        triangleDistortion(glm::dvec3(mesh.positions[t[0]]), glm::dvec3(mesh.positions[t[1]]),
                           glm::dvec3(mesh.positions[t[2]]), flat.positions[t[0]],
                           flat.positions[t[1]], flat.positions[t[2]]);
    report.triangles[f] = d;
    if (!d.measured) {
      ++report.degenerate;
      continue;
    }
    ++report.measured;
    if (d.flipped) ++report.flipped;
    report.minLogAreaRatio = std::min(report.minLogAreaRatio, d.logAreaRatio);
    report.maxLogAreaRatio = std::max(report.maxLogAreaRatio, d.logAreaRatio);
    sumLog += d.logAreaRatio;
    sumLog2 += d.logAreaRatio * d.logAreaRatio;
    report.maxAngleError = std::max(report.maxAngleError, d.maxAngleError);
    report.maxConformal = std::max(report.maxConformal, d.conformal);
    sumConformal += d.conformal;
    sumAngle += d.meanAngleError;
  }
  if (report.measured == 0) {
    report.minLogAreaRatio = report.maxLogAreaRatio = 0.0;
    return report;
  }
  const double m = double(report.measured);
  report.meanLogAreaRatio = sumLog / m;
  report.rmsLogAreaRatio = std::sqrt(sumLog2 / m);
  report.meanAngleError = sumAngle / m;  // every triangle has three corners
  report.meanConformal = sumConformal / m;
  return report;
}

}  // namespace mimic
