#include "mimic/transfer/mask_transfer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>

#include <glm/geometric.hpp>

#include "mimic/geometry/bvh.h"
#include "mimic/geometry/cylindrical_flattening.h"
#include "mimic/util/json_reader.h"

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
    return Error{what +
                 ": not a face: nose_tip does not stand out in front of the eyes (it lies "
                 "in the plane of the eye corners and chin -> forehead_top)"};
  f.front = glm::normalize(front);
  // up ^ front points to the subject's left (+X for +Y up, +Z front). Swapped _l/_r ids would
  // transfer a mirrored mask, which no later step can detect.
  if (glm::dot(eyes[0] - eyes[3], glm::cross(f.up, f.front)) <= 0.0)
    return Error{what +
                 ": left and right are swapped: eye_outer_l must be on the subject's left of "
                 "eye_outer_r (seen from the front, chin below, forehead_top above)"};
  return f;
}

// Height of the nose tip in front of the mean of the inner eye corners and the mouth corners,
// along the normal of the plane spanned by the eye line and the face's up: a local protrusion,
// which a ball's curvature does not fake as an average over the whole face would.
double noseProminence(const Landmarks& lm, const FaceFrame& frame) {
  const glm::dvec3 eyeLine = *lm.find("eye_outer_l") - *lm.find("eye_outer_r");
  glm::dvec3 n = glm::cross(eyeLine, frame.up);
  if (!(glm::length(n) > 0.0)) return 0.0;
  n = glm::normalize(n);
  const glm::dvec3 mean = 0.25 * (*lm.find("eye_inner_l") + *lm.find("eye_inner_r") +
                                  *lm.find("mouth_corner_l") + *lm.find("mouth_corner_r"));
  return glm::dot(*lm.find("nose_tip") - mean, n);
}

Status checkState(const TransferState& st, const ControlGrid& grid) {
  const Cylinder& c = st.faceChart.cylinder;
  if (Status s = checkCylinder(c, "previous transfer state: face cylinder"); !s) return s;
  if (std::abs(glm::length(st.faceChart.front) - 1.0) > 1e-6 ||
      std::abs(glm::dot(st.faceChart.front, glm::normalize(c.axis))) > 1e-6)
    return Error{
        "previous transfer state: the chart's front must be a unit vector orthogonal "
        "to the axis"};
  if (st.nodes.size() != grid.points.size())
    return Error{"previous transfer state: " + std::to_string(st.nodes.size()) +
                 " nodes, the mask has " + std::to_string(grid.points.size()) +
                 " control points (a state from another mask?)"};
  for (const glm::dvec2& n : st.nodes)
    if (!std::isfinite(n.x) || !std::isfinite(n.y))
      return Error{"previous transfer state: a node is not finite"};
  for (const TargetCorrection& k : st.corrections)
    if (!std::isfinite(k.offset.x) || !std::isfinite(k.offset.y) || !std::isfinite(k.landmark.x) ||
        !std::isfinite(k.landmark.y))
      return Error{"previous transfer state: /corrections/" + k.id + ": not finite"};
  return Status::success();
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

const TargetCorrection* TransferState::findCorrection(const std::string& id) const {
  for (const TargetCorrection& k : corrections)
    if (k.id == id) return &k;
  return nullptr;
}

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
  if (!(correctionTolerance >= 0.0) || !std::isfinite(correctionTolerance)) {
    if (error) *error = "correctionTolerance must be finite and >= 0";
    return false;
  }
  if (!(minNoseProminence >= 0.0) || !std::isfinite(minNoseProminence)) {
    if (error) *error = "minNoseProminence must be finite and >= 0";
    return false;
  }
  if (!(maxLandmarkDistance > 0.0) || !std::isfinite(maxLandmarkDistance)) {
    if (error) *error = "maxLandmarkDistance must be finite and > 0";
    return false;
  }
  return true;
}

Expected<TransferResult> transferMask(const WrinkleMask& reference, const TriMesh& face,
                                      const Landmarks& landmarks, const TransferOptions& options,
                                      const TransferState* previous) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.validate(&why)) return Error{"transfer options: " + why};
  if (Status s = validateMask(reference); !s) return s.error();
  MeshCheckOptions meshCheck;
  meshCheck.requireManifold = false;
  if (Status s = checkMesh(face, meshCheck); !s) return withContext(s.error(), "face");
  if (Status s = checkLandmarks(landmarks); !s) return s.error();
  if (previous)
    if (Status s = checkState(*previous, reference.grid); !s) return s.error();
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
  // A face's nose stands out in front of its eyes and mouth by about a third of the eyes' width
  // (the reference mask: 0.36); landmarks placed on a plane, a box side or a ball do not.
  const double eyeWidth =
      glm::length(*landmarks.find("eye_outer_l") - *landmarks.find("eye_outer_r"));
  const double prominence = noseProminence(landmarks, *faceFrm);
  if (prominence < options.minNoseProminence * eyeWidth)
    return Error{landmarks.source + ": not a face: nose_tip stands " + mm(prominence) +
                 " mm in front of the inner eye corners and mouth corners (at least " +
                 mm(options.minNoseProminence * eyeWidth) + " mm, " +
                 mm(100.0 * options.minNoseProminence) +
                 " % of the outer eye corners' distance, expected)"};

  Expected<MaskMesh> refMesh = tessellateMask(reference, options.tessellation);
  if (!refMesh) return refMesh.error();
  std::vector<glm::dvec3> refPoints(refMesh->mesh.positions.begin(), refMesh->mesh.positions.end());
  std::vector<glm::dvec3> facePoints(face.positions.begin(), face.positions.end());
  TransferResult result;
  TransferReport& report = result.report;
  Expected<CylinderChart> refChart =
      fitChart(refPoints, *refFrame, options.cylinder, "reference mask", &report.referenceCylinder);
  if (!refChart) return refChart.error();
  // A rerun keeps the face's chart, so that the stored nodes keep their meaning.
  Expected<CylinderChart> faceChart =
      previous ? Expected<CylinderChart>(previous->faceChart)
               : fitChart(facePoints, *faceFrm, options.cylinder, "face", &report.faceCylinder);
  if (!faceChart) return faceChart.error();
  report.faceCylinder = faceChart->cylinder;
  report.restarted = previous != nullptr;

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
  std::vector<glm::dvec2> landmarkChart;  // per fixed node: its landmark's (s, h)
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
    glm::dvec2 pin(t.s, t.h);
    landmarkChart.push_back(pin);
    if (previous)
      if (const TargetCorrection* k = previous->findCorrection(cp.id)) pin += k->offset;
    fixed.push_back({node, pin});
    fixedIds.push_back(cp.id);
  }
  springs.nodeCount = rest.size();
  RelaxationState state{initialGuess(rest, fixed), {}};
  if (previous) {
    // From the stored nodes, with the stored pins moved to the new ones and the rest of the
    // grid following by the same interpolation as from scratch: a moved landmark drags its
    // neighbourhood along instead of ringing through the lightly damped grid.
    std::copy(previous->nodes.begin(), previous->nodes.end(), state.positions.begin());
    for (size_t f = 0; f < fixed.size(); ++f) {
      const TargetCorrection* k = previous->findCorrection(fixedIds[f]);
      state.positions[fixed[f].node] = k ? k->landmark + k->offset : fixed[f].target;
    }
    state.positions = initialGuess(state.positions, fixed);
  }
  Expected<RelaxationSummary> relax = relaxSprings(springs, fixed, state, options.relaxation);
  if (!relax) return withContext(relax.error(), "mask relaxation");
  report.relaxation = *relax;
  report.firstPassIterations = relax->iterations;

  // 4. Back onto the face. The surface passes through the characteristic points' (u, v) only
  // approximately where the grid was pinned, so the targets are corrected by the residual
  // measured in the chart and the relaxation restarted from its state (a fixed-point iteration
  // on the targets, options.targetCorrections times).
  result.mask = reference;
  const double r = faceChart->cylinder.radius;
  // Where a ray misses (a hole such as a scan's open eyes, or past the face's border) the
  // control point keeps its (s, h) and takes the radial offset interpolated from its
  // neighbours (a discrete harmonic fill over the grid), so that the mask spans the hole. The
  // closest point of the surface would snap it onto the hole's rim, folding the grid there and
  // pinning the points nearby: the target corrections could then not move them.
  std::vector<double> radial(grid.points.size(), 0.0);
  std::vector<size_t> missed;
  auto fillMissed = [&] {
    if (missed.empty()) return;
    std::vector<char> isMissed(grid.points.size(), 0);
    for (size_t k : missed) isMissed[k] = 1;
    double mean = 0.0;
    size_t hits = 0;
    for (int j = 1; j + 1 < nv; ++j)
      for (int i = 1; i + 1 < nu; ++i) {
        const size_t k = size_t(i) + size_t(nu) * size_t(j);
        if (!isMissed[k]) mean += radial[k], ++hits;
      }
    for (size_t k : missed) radial[k] = hits ? mean / double(hits) : 0.0;
    // Gauss-Seidel on the interior 8-neighbourhood until the offsets settle to 1 um.
    for (int sweep = 0; sweep < 10000; ++sweep) {
      double change = 0.0;
      for (size_t k : missed) {
        const int i = int(k % size_t(nu)), j = int(k / size_t(nu));
        double sum = 0.0;
        int count = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj;
            if ((di == 0 && dj == 0) || a < 1 || b < 1 || a > nu - 2 || b > nv - 2) continue;
            sum += radial[size_t(a) + size_t(nu) * size_t(b)];
            ++count;
          }
        const double v = count ? sum / count : radial[k];
        change = std::max(change, std::abs(v - radial[k]));
        radial[k] = v;
      }
      if (change < 1e-3) break;
    }
    for (size_t k : missed) {
      const glm::dvec2 sh = state.positions[k];
      result.mask.grid.points[k] = unflattenPoint(*faceChart, {sh.x, sh.y, radial[k]});
    }
  };
  auto project = [&] {
    report.projectedByRay = report.projectedByFallback = report.extrapolated = 0;
    missed.clear();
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
          radial[k] = hit->t;
          ++report.projectedByRay;
        } else {
          missed.push_back(k);
          ++report.projectedByFallback;
        }
      }
    fillMissed();
  };
  project();
  // (s, h) of each transferred characteristic point minus its landmark's.
  std::vector<glm::dvec2> residual(fixed.size());
  auto measure = [&] {
    report.maxChartResidual = 0.0;
    for (size_t f = 0; f < fixed.size(); ++f) {
      const CylinderCoordinates got =
          flattenPoint(*faceChart, pointPosition(result.mask, *result.mask.findPoint(fixedIds[f])));
      residual[f] = glm::dvec2(got.s, got.h) - landmarkChart[f];
      report.maxChartResidual = std::max(report.maxChartResidual, glm::length(residual[f]));
    }
  };
  measure();
  const double initialEnergy = report.relaxation.initialEnergy;
  for (int pass = 0;
       pass < options.targetCorrections && report.maxChartResidual > options.correctionTolerance;
       ++pass) {
    for (size_t f = 0; f < fixed.size(); ++f) fixed[f].target -= residual[f];
    ++report.correctionPasses;
    relax = relaxSprings(springs, fixed, state, options.relaxation);
    if (!relax) return withContext(relax.error(), "mask relaxation");
    report.relaxation.iterations += relax->iterations;
    report.relaxation.finalEnergy = relax->finalEnergy;
    report.relaxation.converged = relax->converged;
    report.relaxation.reason = relax->reason;
    project();
    measure();
  }
  result.state.faceChart = *faceChart;
  result.state.nodes.assign(state.positions.begin(),
                            state.positions.begin() + long(grid.points.size()));
  for (size_t f = 0; f < fixed.size(); ++f)
    result.state.corrections.push_back(
        {fixedIds[f], fixed[f].target - landmarkChart[f], landmarkChart[f]});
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

namespace {
using Json = JsonReader::Json;
Json vec(const glm::dvec3& v) {
  return {v.x, v.y, v.z};
}
Json vec(const glm::dvec2& v) {
  return {v.x, v.y};
}
constexpr const char* kStateFormat = "mimic-transfer-state";
}  // namespace

std::string serializeTransferState(const TransferState& state) {
  Json root;
  root["format"] = kStateFormat;
  root["version"] = 1;
  const Cylinder& c = state.faceChart.cylinder;
  root["chart"] = {{"origin", vec(c.origin)},
                   {"axis", vec(c.axis)},
                   {"radius", c.radius},
                   {"front", vec(state.faceChart.front)}};
  Json nodes = Json::array();
  for (const glm::dvec2& n : state.nodes) nodes.push_back(vec(n));
  root["nodes"] = std::move(nodes);
  Json corr = Json::object();
  for (const TargetCorrection& k : state.corrections)
    corr[k.id] = {{"offset", vec(k.offset)}, {"landmark", vec(k.landmark)}};
  root["corrections"] = std::move(corr);
  return root.dump() + "\n";  // nlohmann writes the shortest round-tripping doubles
}

Expected<TransferState> parseTransferState(const std::string& text, const std::string& sourceName) {
  JsonReader r(sourceName);
  Expected<Json> parsed = r.parse(text);
  if (!parsed) return parsed.error();
  const Json& root = *parsed;
  if (!root.is_object()) return Error{sourceName + ": must be a JSON object"};
  if (r.string(root, "", "format", "") != kStateFormat || r.integer(root, "", "version", 0) != 1)
    return Error{sourceName + ": not a " + kStateFormat + " version 1 file"};
  TransferState st;
  if (const Json* chart = r.object(root, "", "chart")) {
    double o[3] = {0, 0, 0}, a[3] = {0, 1, 0}, f[3] = {0, 0, 1};
    if (const Json* v = r.array(*chart, "/chart", "origin")) r.vector(*v, "/chart/origin", 3, o);
    if (const Json* v = r.array(*chart, "/chart", "axis")) r.vector(*v, "/chart/axis", 3, a);
    if (const Json* v = r.array(*chart, "/chart", "front")) r.vector(*v, "/chart/front", 3, f);
    st.faceChart.cylinder = {
        {o[0], o[1], o[2]}, {a[0], a[1], a[2]}, r.number(*chart, "/chart", "radius", 1.0)};
    st.faceChart.front = {f[0], f[1], f[2]};
    st.faceChart.side = glm::cross(st.faceChart.cylinder.axis, st.faceChart.front);
  }
  if (const Json* nodes = r.array(root, "", "nodes"))
    for (size_t i = 0; i < nodes->size(); ++i) {
      double v[2] = {0, 0};
      r.vector((*nodes)[i], JsonReader::path("/nodes", i), 2, v);
      st.nodes.emplace_back(v[0], v[1]);
    }
  if (const Json* corr = r.object(root, "", "corrections"))
    for (auto it = corr->begin(); it != corr->end(); ++it) {
      const std::string at = JsonReader::path("/corrections", it.key());
      if (!it.value().is_object()) {
        r.fail(at, "must be an object {\"offset\": [ds, dh], \"landmark\": [s, h]}");
        continue;
      }
      double off[2] = {0, 0}, lm[2] = {0, 0};
      if (const Json* v = r.array(it.value(), at, "offset"))
        r.vector(*v, JsonReader::path(at, "offset"), 2, off);
      if (const Json* v = r.array(it.value(), at, "landmark"))
        r.vector(*v, JsonReader::path(at, "landmark"), 2, lm);
      st.corrections.push_back({it.key(), {off[0], off[1]}, {lm[0], lm[1]}});
    }
  if (!r.ok()) return r.summary();
  const Cylinder& c = st.faceChart.cylinder;
  if (Status s = checkCylinder(c, sourceName + ": /chart"); !s) return s.error();
  if (std::abs(glm::length(c.axis) - 1.0) > 1e-9 ||
      std::abs(glm::length(st.faceChart.front) - 1.0) > 1e-9 ||
      std::abs(glm::dot(c.axis, st.faceChart.front)) > 1e-9)
    return Error{sourceName + ": /chart: axis and front must be orthogonal unit vectors"};
  return st;
}

}  // namespace mimic
