#pragma once
// Transfer of the reference wrinkle mask to a new face (Viaud & Yahia 1992, section 3.2).
//
// In: a wrinkle mask (normally referenceMask()), the new face as a TriMesh (mm), and the new
// face's landmarks (landmarks.h). Out: a WrinkleMask with the same wrinkles, points and (u, v)
// whose control grid lies on the new face, plus a report.
//
// Pipeline:
//  1. Cylinders: the mask's tessellated mesh and the face's vertices are each fitted with a
//     cylinder (cylinder_fit.h), starting from an axis along forehead_top - chin (the face's
//     own up) through the points' centroid, pushed back by the points' extent.
//  2. Charts: both are unrolled facing the direction from the eye midpoint toward the nose tip
//     (orthogonalised to the axis), so the seam is behind the head.
//  3. Springs: the mask's control points, flattened, are the nodes of a grid spring mesh
//     (rows, columns and both diagonals); each characteristic point that has a landmark adds a
//     node tied by springs to the four interior control points around it, all rest lengths from
//     the reference chart. Those nodes are fixed at their landmarks' positions in the new chart
//     and the grid is relaxed (spring_relaxation.h) from an inverse-distance-weighted guess.
//  4. Projection: each relaxed interior control point is unflattened onto the new cylinder and
//     a ray along the cylinder's radial direction, cast both ways, meets the face (BVH). Where
//     it misses (holes such as a scan's open eyes, the face's border), the point keeps its
//     (s, h) and takes the radial offset interpolated from its neighbours (a harmonic fill),
//     so the mask spans the hole; counted as a fallback. Outer-ring control points, which only
//     shape the border tangents and usually lie beyond the face, are extrapolated: placed at the
//     reference's radial offset from the new cylinder. Because the spline surface passes through a
//     characteristic point's (u, v) only approximately where its four control points were pinned,
//     the pinned targets are then shifted by the residual measured in the new chart and the
//     relaxation is restarted from its state, targetCorrections times.
//
//     The corrections stop once every characteristic point is within correctionTolerance of
//     its landmark in the chart.
//
// Rerun (the paper: "he may move some points over the 3D surface, and rerun the relaxation"):
// a result's `state` (the face's chart, the relaxed grid nodes, the pins and their corrections)
// passed back as `previous` restarts from there instead of from scratch: the face's cylinder is
// not refitted (the same chart, so the stored (s, h) keep their meaning), each landmark's target
// keeps its correction, and the grid starts at the stored nodes displaced by the interpolated
// moves of the pins (as initialGuess). With unchanged landmarks the relaxation is at rest at
// once (zero iterations); a moved landmark moves its point and drags its neighbourhood along.
//
// Errors (Expected): an invalid mask, a face that fails checkMesh (non-manifold allowed) or
// has no triangles, landmarks that fail checkLandmarks, a landmark farther than
// maxLandmarkDistance from the face (named), left and right landmarks swapped (the face would
// be mirrored), landmarks that are no face's (a nose that does not stand out: see
// minNoseProminence), invalid options, a cylinder fit that fails or is unusable (its first
// warning), a previous state that does not belong to this mask (node count) or is not finite, a
// relaxation error.

#include <string>
#include <vector>

#include "mimic/geometry/cylinder_fit.h"
#include "mimic/geometry/cylindrical_flattening.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/transfer/landmarks.h"
#include "mimic/transfer/spring_relaxation.h"
#include "mimic/util/expected.h"

namespace mimic {

struct TransferOptions {
  CylinderFitOptions cylinder;
  // Looser than RelaxationOptions' defaults: 1e-4 of a ~10 mm cell is a micrometre, far below
  // what the projection onto the face resolves. Light damping: the mask's grid is pinned at a
  // few scattered nodes, so its slow modes dominate; 0.01 took 1803 steps on the test face
  // where 0.05 took 6353 (docs/transfer.md).
  RelaxationOptions relaxation = [] {
    RelaxationOptions o;
    o.speedTolerance = 1e-5;
    o.forceTolerance = 1e-4;
    o.dampingRatio = 0.01;
    return o;
  }();
  TessellationOptions tessellation;   // for the reference mesh and the report's wrinkle vertices
  double maxLandmarkDistance = 10.0;  // mm from the face surface
  // The nose tip must stand this fraction of the outer eye corners' distance in front of the
  // mean of the inner eye corners and mouth corners (the reference mask: 0.36; its landmarks
  // moved onto a plane: 0, onto a ball of radius 80 mm: 0.13): the test that the landmarks
  // belong to a face at all.
  double minNoseProminence = 0.2;
  // At most this many passes that shift the pinned targets by the residual left in the chart
  // and relax again (step 4 of the pipeline); 0 keeps the first relaxation.
  int targetCorrections = 10;
  // The passes stop when every characteristic point is this close to its landmark in the
  // chart, mm.
  double correctionTolerance = 0.05;

  bool validate(std::string* error) const;
};

struct LandmarkResidual {
  std::string id;
  double distance = 0.0;  // mm, transferred point on the new mask surface to its landmark
};

// A characteristic point's pin in the chart: its landmark's position (s, h) and what the
// target corrections added to it, mm.
struct TargetCorrection {
  std::string id;
  glm::dvec2 offset{0.0};    // pinned target minus landmark
  glm::dvec2 landmark{0.0};  // the landmark's (s, h) when the state was stored
};

// Where a transfer stopped, to rerun from (see the contract).
struct TransferState {
  CylinderChart faceChart;
  std::vector<glm::dvec2> nodes;  // (s, h) of the mask's control points, i + nu * j, mm
  std::vector<TargetCorrection> corrections;

  const TargetCorrection* findCorrection(const std::string& id) const;
};

struct TransferReport {
  Cylinder referenceCylinder, faceCylinder;
  std::vector<LandmarkResidual> landmarks;
  double maxLandmarkResidual = 0.0;
  // Interior control points placed by ray, by the fill where the ray missed; outer ring.
  size_t projectedByRay = 0, projectedByFallback = 0, extrapolated = 0;
  double rayFraction = 0.0;  // projectedByRay / (interior control points)
  double meanWrinkleDistance = 0.0, maxWrinkleDistance = 0.0;  // mm, wrinkle vertices to face
  RelaxationSummary relaxation;                                // iterations summed over all passes
  int firstPassIterations = 0;    // of the first relaxation (0: the start was at rest)
  int correctionPasses = 0;       // target corrections actually run
  double maxChartResidual = 0.0;  // mm, largest (s, h) distance of a point to its landmark
  bool restarted = false;         // started from a previous state
  double seconds = 0.0;
};

struct TransferResult {
  WrinkleMask mask;
  TransferReport report;
  TransferState state;
};

// `previous`: a state returned by an earlier transfer of the same reference mask onto the same
// face, or null to start from scratch.
Expected<TransferResult> transferMask(const WrinkleMask& reference, const TriMesh& face,
                                      const Landmarks& landmarks,
                                      const TransferOptions& options = {},
                                      const TransferState* previous = nullptr);

// The state as JSON, doubles written to round-trip exactly:
//   {"format": "mimic-transfer-state", "version": 1,
//    "chart": {"origin": [x, y, z], "axis": [x, y, z], "radius": r, "front": [x, y, z]},
//    "nodes": [[s, h], ...],
//    "corrections": {"nose_tip": {"offset": [ds, dh], "landmark": [s, h]}, ...}}
// parseTransferState reads it back, every problem with its JSON path.
std::string serializeTransferState(const TransferState& state);
Expected<TransferState> parseTransferState(const std::string& text, const std::string& sourceName);

}  // namespace mimic
