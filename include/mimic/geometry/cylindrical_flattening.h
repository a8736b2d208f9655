#pragma once
// Cylindrical flattening (Viaud & Yahia 1992, §3.1): a mask or a face is projected onto its
// fitted cylinder (cylinder_fit.h) and the cylinder is unrolled into a 2D chart.
//
// Chart coordinates of a point P, for a cylinder (origin O, unit axis a, radius r) and a unit
// `front` direction orthogonal to a:
//   h = <P - O, a>                      height along the axis, mm
//   q = P - O - h a                     radial vector
//   theta = atan2(<q, side>, <q, front>) in (-pi, pi], side = a ^ front
//   s = r theta                         arc length on the cylinder, mm
//   radialOffset = |q| - r              signed distance outside the cylinder, mm
// so theta = 0 (the middle of the chart) faces `front` and the seam (theta = +-pi) is behind.
// With Mimic's frame (axis +Y, front +Z) side is +X: the chart reads like a front view, s to the
// subject's left, h up. The inverse map is exact: unflattenPoint(flattenPoint(P)) == P up to
// rounding, on and off the cylinder (a point on the axis flattens to theta = 0, offset -r).
//
// By default `front` is the mean of the unit radial directions of the points being flattened,
// so a face sits in the middle of the chart, away from the seam. Errors (Expected): an invalid
// cylinder, a front direction that is not finite or is parallel to the axis, points whose radial
// directions cancel out (they surround the axis evenly: give a front), non-finite points.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/cylinder_fit.h"
#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic {

struct CylinderChart {
  Cylinder cylinder;      // unit axis, radius > 0
  glm::dvec3 front{0.0};  // unit, orthogonal to the axis: theta = 0
  glm::dvec3 side{0.0};   // axis ^ front: theta = +pi/2
};

// Chart with the given front (projected onto the plane orthogonal to the axis).
Expected<CylinderChart> makeCylinderChart(const Cylinder& cylinder, const glm::dvec3& front);
// Chart facing the mean radial direction of `points`.
Expected<CylinderChart> makeCylinderChartFacing(const Cylinder& cylinder,
                                                const std::vector<glm::dvec3>& points);
Expected<CylinderChart> makeCylinderChartFacing(const Cylinder& cylinder,
                                                const std::vector<glm::vec3>& points);

struct CylinderCoordinates {
  double s = 0.0;             // r * theta, mm, in (-pi r, pi r]
  double h = 0.0;             // height along the axis, mm
  double radialOffset = 0.0;  // distance to the axis minus r, mm
};

CylinderCoordinates flattenPoint(const CylinderChart& chart, const glm::dvec3& p);
glm::dvec3 unflattenPoint(const CylinderChart& chart, const CylinderCoordinates& c);
// theta of p in (-pi, pi]; 0 on the axis.
double chartAngle(const CylinderChart& chart, const glm::dvec3& p);

struct FlattenedMesh {
  std::vector<glm::dvec2> positions;  // (s, h) per vertex, mm
  std::vector<double> radialOffsets;  // per vertex, mm
  // Triangles whose corners straddle the seam (their theta spread exceeds pi): their flat image
  // wraps across the whole chart and is left out of distortion statistics.
  std::vector<uint32_t> seamTriangles;
};

// Flattens every vertex. Errors: the mesh fails checkMesh (non-manifold allowed), the chart is
// invalid.
Expected<FlattenedMesh> flattenMesh(const TriMesh& mesh, const CylinderChart& chart);

// Distortion of one triangle from 3D to the chart. The linear map from the triangle's own plane
// to the chart has singular values sigma1 >= sigma2.
struct TriangleDistortion {
  bool measured = false;        // false: degenerate in 3D or 2D, or across the seam
  double logAreaRatio = 0.0;    // ln(area 2D / area 3D) = ln(sigma1 sigma2)
  double maxAngleError = 0.0;   // max over corners |angle 2D - angle 3D|, radians
  double meanAngleError = 0.0;  // mean over the three corners, radians
  double conformal = 1.0;       // sigma1 / sigma2 >= 1 (1: angles preserved)
  bool flipped = false;         // the chart reverses its orientation (folds)
};

struct DistortionReport {
  std::vector<TriangleDistortion> triangles;  // one per mesh triangle
  size_t measured = 0;
  size_t degenerate = 0;  // zero area in 3D or in the chart
  size_t seamCrossing = 0;
  size_t flipped = 0;  // measured triangles that the chart turns over
  // Over measured triangles:
  double minLogAreaRatio = 0.0, maxLogAreaRatio = 0.0;
  double meanLogAreaRatio = 0.0, rmsLogAreaRatio = 0.0;
  double maxAngleError = 0.0;   // radians, worst corner
  double meanAngleError = 0.0;  // radians, mean |angle difference| over all measured corners
  double maxConformal = 1.0, meanConformal = 1.0;
};

// Errors: the flat mesh does not belong to the mesh (vertex count), the mesh fails checkMesh.
Expected<DistortionReport> measureDistortion(const TriMesh& mesh, const FlattenedMesh& flat);

}  // namespace mimic
