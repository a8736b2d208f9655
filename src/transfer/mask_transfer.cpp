#include "mimic/transfer/mask_transfer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "mimic/geometry/bvh.h"
#include "mimic/geometry/cylindrical_flattening.h"

namespace mimic {

namespace {

std::string mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

struct FaceFrame {
  glm::dvec3 up{0.0}, front{0.0};
};

// The face's own up (chin -> forehead top) and front (eye midpoint -> nose tip, made
// orthogonal to up), from four eye corners, nose tip, chin and forehead top.
Expected<FaceFrame> faceFrame(const glm::dvec3 eyes[4], const glm::dvec3& noseTip,
                              const glm::dvec3& chin, const glm::dvec3& foreheadTop,
                              const std::string& what) {
  FaceFrame f;
  const glm::dvec3 up = foreheadTop - chin;
  if (!(glm::length(up) > 0.0)) return Error{what + ": forehead_top and chin coincide"};
  f.up = glm::normalize(up);
  const glm::dvec3 eyeMid = 0.25 * (eyes[0] + eyes[1] + eyes[2] + eyes[3]);
  glm::dvec3 front = noseTip - eyeMid;
  front -= glm::dot(front, f.up) * f.up;
  if (!(glm::length(front) > 1e-6 * glm::length(up)))
    return Error{what + ": the nose tip does not stand out of the eyes' plane along the face"};
  f.front = glm::normalize(front);
  return f;
}

Expected<CylinderChart> fitChart(const std::vector<glm::dvec3>& points, const FaceFrame& frame,
                                 const CylinderFitOptions& options, const std::string& what,
                                 Cylinder* fitted) {
  glm::dvec3 centroid(0.0);
  for (const glm::dvec3& p : points) centroid += p;
  centroid /= double(points.size());
  double extent = 0.0;
  for (const glm::dvec3& p : points) extent = std::max(extent, glm::length(p - centroid));
  Cylinder start;
  start.axis = frame.up;
  start.origin = centroid - frame.front * extent;
  start.radius = extent;
  Expected<CylinderFitSummary> fit = fitCylinder(points, start, options);
  if (!fit) return withContext(fit.error(), what + " cylinder");
  if (!fit->usable)
    return Error{what + " cylinder: unusable fit: " +
                 (fit->warnings.empty() ? fit->termination : fit->warnings.front())};
  Cylinder c = fit->cylinder;
  if (glm::dot(c.axis, frame.up) < 0.0) c.axis = -c.axis;  // keep h growing upward
  *fitted = c;
  return makeCylinderChart(c, frame.front);
}

glm::dvec3 radialDirection(const CylinderChart& chart, const glm::dvec3& p) {
  const Cylinder& c = chart.cylinder;
  glm::dvec3 q = p - c.origin;
  q -= glm::dot(q, c.axis) * c.axis;
  const double len = glm::length(q);
  return len > 0.0 ? q / len : chart.front;
}

}  // namespace

bool TransferOptions::validate(std::string* error) const {
  if (!cylinder.validate(error)) return false;
  if (!relaxation.validate(error)) return false;
  Status t = tessellation.validate();
  if (!t) {
    if (error) *error = t.error().message;
    return false;
  }
  if (targetCorrections < 0 || targetCorrections > 100) {
    if (error) *error = "targetCorrections must be in [0, 100]";
    return false;
  }
  if (!(maxLandmarkDistance > 0.0) || !std::isfinite(maxLandmarkDistance)) {
    if (error) *error = "maxLandmarkDistance must be finite and > 0";
    return false;
  }
  return true;
}

Expected<TransferResult> transferMask(const WrinkleMask& reference, const TriMesh& face,
                                      const Landmarks& landmarks, const TransferOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.validate(&why)) return Error{"transfer options: " + why};
  if (Status s = validateMask(reference); !s) return s.error();
  MeshCheckOptions meshCheck;
  meshCheck.requireManifold = false;
  if (Status s = checkMesh(face, meshCheck); !s) return withContext(s.error(), "face");
  if (Status s = checkLandmarks(landmarks); !s) return s.error();
  Expected<TriangleBvh> bvh = TriangleBvh::build(face);
  if (!bvh) return withContext(bvh.error(), "face");

  // Landmarks must lie on the face: one picked on another mesh or in other units is caught here.
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const double d = bvh->closestPoint(landmarks.positions[i]).distance;
    if (d > options.maxLandmarkDistance)
      return Error{landmarks.source + ": /landmarks/" + landmarks.ids[i] + ": is " + mm(d) +
                   " mm from the face surface (at most " + mm(options.maxLandmarkDistance) +
                   " mm allowed)"};
  }

  // 1-2. Cylinders and charts.
  auto refPoint = [&](const char* id) {
    return pointPosition(reference, *reference.findPoint(id));
  };
  const char* eyeIds[4] = {"eye_outer_l", "eye_inner_l", "eye_inner_r", "eye_outer_r"};
  glm::dvec3 refEyes[4], faceEyes[4];
  for (int k = 0; k < 4; ++k) {
    refEyes[k] = refPoint(eyeIds[k]);
    faceEyes[k] = *landmarks.find(eyeIds[k]);
  }
  Expected<FaceFrame> refFrame = faceFrame(refEyes, refPoint("nose_tip"), refPoint("chin"),
                                           refPoint("forehead_top"), "reference mask");
  if (!refFrame) return refFrame.error();
  Expected<FaceFrame> faceFrm =
      faceFrame(faceEyes, *landmarks.find("nose_tip"), *landmarks.find("chin"),
                *landmarks.find("forehead_top"), landmarks.source);
  if (!faceFrm) return faceFrm.error();

  Expected<MaskMesh> refMesh = tessellateMask(reference, options.tessellation);
  if (!refMesh) return refMesh.error();
  std::vector<glm::dvec3> refPoints(refMesh->mesh.positions.begin(), refMesh->mesh.positions.end());
  std::vector<glm::dvec3> facePoints(face.positions.begin(), face.positions.end());
  TransferResult result;
  TransferReport& report = result.report;
  Expected<CylinderChart> refChart =
      fitChart(refPoints, *refFrame, options.cylinder, "reference mask", &report.referenceCylinder);
  if (!refChart) return refChart.error();
  Expected<CylinderChart> faceChart =
      fitChart(facePoints, *faceFrm, options.cylinder, "face", &report.faceCylinder);
  if (!faceChart) return faceChart.error();

  // 3. The grid spring mesh, plus one node per characteristic point with a landmark.
  const ControlGrid& grid = reference.grid;
  const int nu = grid.nu, nv = grid.nv;
  std::vector<glm::dvec2> rest;
  std::vector<double> offsets;
  for (const glm::dvec3& p : grid.points) {
    const CylinderCoordinates c = flattenPoint(*refChart, p);
    rest.emplace_back(c.s, c.h);
    offsets.push_back(c.radialOffset);
  }
  SpringMesh springs = springMeshFromGrid(rest, nu, nv);
  std::vector<FixedNode> fixed;
  std::vector<std::string> fixedIds;
  for (const CharacteristicPoint& cp : reference.points) {
    const glm::dvec3* target = landmarks.find(cp.id);
    if (!target) continue;
    const CylinderCoordinates c = flattenPoint(*refChart, pointPosition(reference, cp));
    const CylinderCoordinates t = flattenPoint(*faceChart, *target);
    const uint32_t node = uint32_t(rest.size());
    rest.emplace_back(c.s, c.h);
    const int a = std::clamp(int(std::floor(cp.uv.x)), 0, nu - 4);
    const int b = std::clamp(int(std::floor(cp.uv.y)), 0, nv - 4);
    for (int dj = 1; dj <= 2; ++dj)
      for (int di = 1; di <= 2; ++di) {
        const uint32_t g = uint32_t((a + di) + nu * (b + dj));
        springs.springs.push_back({node, g});
        springs.restLengths.push_back(glm::length(rest[g] - rest[node]));
      }
    fixed.push_back({node, {t.s, t.h}});
    fixedIds.push_back(cp.id);
  }
  springs.nodeCount = rest.size();
  RelaxationState state{initialGuess(rest, fixed), {}};
  Expected<RelaxationSummary> relax = relaxSprings(springs, fixed, state, options.relaxation);
  if (!relax) return withContext(relax.error(), "mask relaxation");
  report.relaxation = *relax;

  // 4. Back onto the face. The surface passes through the characteristic points' (u, v) only
  // approximately where the grid was pinned, so the targets are corrected by the residual
  // measured in the chart and the relaxation restarted from its state (a fixed-point iteration
  // on the targets, options.targetCorrections times).
  result.mask = reference;
  const double r = faceChart->cylinder.radius;
  auto project = [&] {
    report.projectedByRay = report.projectedByFallback = report.extrapolated = 0;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const size_t k = size_t(i) + size_t(nu) * size_t(j);
        const glm::dvec2 sh = state.positions[k];
        const bool outer = i == 0 || j == 0 || i == nu - 1 || j == nv - 1;
        if (outer) {
          result.mask.grid.points[k] = unflattenPoint(*faceChart, {sh.x, sh.y, offsets[k]});
          ++report.extrapolated;
          continue;
        }
        const glm::dvec3 onCylinder = unflattenPoint(*faceChart, {sh.x, sh.y, 0.0});
        const glm::dvec3 dir = radialDirection(*faceChart, onCylinder);
        // Inward no farther than 0.9 r: past the axis the ray would meet the back of the head.
        const std::optional<RayHit> hit = bvh->intersect(onCylinder, dir, -0.9 * r, 2.0 * r);
        if (hit) {
          result.mask.grid.points[k] = hit->point;
          ++report.projectedByRay;
        } else {
          result.mask.grid.points[k] = bvh->closestPoint(onCylinder).point;
          ++report.projectedByFallback;
        }
      }
  };
  project();
  const double initialEnergy = report.relaxation.initialEnergy;
  for (int pass = 0; pass < options.targetCorrections; ++pass) {
    for (size_t f = 0; f < fixed.size(); ++f) {
      const CylinderCoordinates got =
          flattenPoint(*faceChart, pointPosition(result.mask, *result.mask.findPoint(fixedIds[f])));
      const CylinderCoordinates want = flattenPoint(*faceChart, *landmarks.find(fixedIds[f]));
      fixed[f].target += glm::dvec2(want.s - got.s, want.h - got.h);
    }
    relax = relaxSprings(springs, fixed, state, options.relaxation);
    if (!relax) return withContext(relax.error(), "mask relaxation");
    report.relaxation.iterations += relax->iterations;
    report.relaxation.finalEnergy = relax->finalEnergy;
    report.relaxation.converged = relax->converged;
    report.relaxation.reason = relax->reason;
    project();
  }
  report.relaxation.initialEnergy = initialEnergy;
  const size_t interior = report.projectedByRay + report.projectedByFallback;
  report.rayFraction = interior ? double(report.projectedByRay) / double(interior) : 0.0;

  // Report: landmark residuals and how well the wrinkles sit on the face.
  for (size_t f = 0; f < fixedIds.size(); ++f) {
    const glm::dvec3 p = pointPosition(result.mask, *result.mask.findPoint(fixedIds[f]));
    const double d = glm::length(p - *landmarks.find(fixedIds[f]));
    report.landmarks.push_back({fixedIds[f], d});
    report.maxLandmarkResidual = std::max(report.maxLandmarkResidual, d);
  }
  Expected<MaskMesh> newMesh = tessellateMask(result.mask, options.tessellation);
  if (!newMesh) return withContext(newMesh.error(), "transferred mask");
  double sum = 0.0;
  size_t count = 0;
  for (const WrinkleVertices& w : newMesh->wrinkles)
    for (uint32_t v : w.vertices) {
      const double d = bvh->closestPoint(glm::dvec3(newMesh->mesh.positions[v])).distance;
      sum += d;
      ++count;
      report.maxWrinkleDistance = std::max(report.maxWrinkleDistance, d);
    }
  report.meanWrinkleDistance = count ? sum / double(count) : 0.0;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mimic
