#pragma once
// FaceRig: one face ready to animate: the sprung mesh tessellated from its mask, the spring
// network (stiffness varied over the face by the mask's skin zones), the explicit solver of
// eq. 9 and the muscles' force fields. The frame loop is
//   setAmplitudes(...)  ->  advance(1 / fps)  ->  positions()
// and settle() simulates until the skin is at rest under the current forces (for a pose).
//
// Contract: create() fails with the first problem found (an invalid mask or option, a mask
// without actions). Amplitudes are per action in the mask's action order, finite, in
// [0, kMaxActionAmplitude]; setAmplitudes() refuses anything else and leaves the state as it
// was. Positions are in the mesh's vertex order, the same as `mimic export-face` writes.

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/sim/muscle_rig.h"
#include "mimic/sim/spring_solver.h"
#include "mimic/util/expected.h"

namespace mimic {

// About the 99.5th percentile of the default face's node areas (reference mask, default
// tessellation: 7.57 mm^2; its largest node is 10.76), mm^2: the grid the mask's strengths are
// calibrated on, and the largest reference at which the coarse faces fold nothing at amplitude
// 1 (FaceRigOptions::restReferenceArea; docs/muscles.md). Defined in face_rig.cpp.
extern const double kRestReferenceArea;

struct FaceRigOptions {
  TessellationOptions tessellation;
  SpringModelOptions springs;  // stiffnessScale is filled from the mask's skin zones, hingeEdges
                               // from lipHingeRings, restScale from restReferenceArea
  SpringSolverOptions solver;
  bool useSkinZones = true;
  // Rows of each lip, from the mouth's slit, that are kept from passing through the other lip
  // (the spring model's contact surfaces; 0: no contact). See docs/muscles.md.
  int lipContactRows = 6;
  // Signed hinges (SpringModelOptions::hingeEdges) on the interior edges of the triangles that
  // touch the mouth slit's free edges or lie within this many rings of them less one (0: none):
  // a lip's free edge folded over onto the skin beside it costs bending energy, so it comes
  // back when the pose is released (docs/muscles.md, the sprung skin). In [0, 8].
  int lipHingeRings = 1;
  // Signed hinges also under the mouth, on the interior edges but the grid columns' of the
  // triangles with a vertex between the corners' columns from four rows below the lower lip's
  // free row down to this many grid rows below the mentolabial groove (the mask's `mentolabial`
  // wrinkle; 0: none), at grooveHingeScale times the lips' stiffness: under mentalis past full
  // amplitude the chin's upper slope slid up along its tangent plane and rolled the groove's
  // floor over into its roof (docs/muscles.md, "Folds of single actions"). In [0, 16] and
  // [0, 10].
  int grooveHingeRows = 4;
  double grooveHingeScale = 0.5;
  // A floor on the rest feedback per area of skin (and on the jaw's drive, a target against
  // it): a node of area A above this (mm^2) gets k_r and k_n times A / restReferenceArea
  // (SpringModelOptions::restScale), a node at or below it keeps them, so a coarse or larger
  // transferred face's big nodes, which the muscles' force density pulls harder, are not tied
  // down less per mm^2 than the default grid's, and the default grid, the calibration, is
  // unchanged (docs/muscles.md, the sprung skin). 0: the feedback per node everywhere.
  // In [0, 1000].
  double restReferenceArea = kRestReferenceArea;

  Status validate() const;
};

struct SettleOptions {
  double maxSeconds = 4.0;         // simulated time limit
  double speedTolerance = 0.05;    // mm/s: at rest when no node moves faster
  float frameTime = 1.0f / 60.0f;  // the settle loop's frame

  Status validate() const;
};

struct SettleSummary {
  bool converged = false;
  double seconds = 0.0;  // simulated
  int frames = 0;
  double maxSpeed = 0.0;  // mm/s at the end
  double springEnergy = 0.0;
};

class FaceRig {
 public:
  static Expected<FaceRig> create(const WrinkleMask& mask, const FaceRigOptions& options = {});

  const WrinkleMask& mask() const { return mask_; }
  const MaskMesh& restMesh() const { return rest_; }
  const MuscleRig& muscles() const { return muscles_; }
  const SpringSolver& solver() const { return solver_; }

  const std::vector<double>& amplitudes() const { return amplitudes_; }
  Status setAmplitudes(const std::vector<double>& amplitudes);
  Status setAmplitude(const std::string& action, double amplitude);
  Status setExpression(const std::string& expression);

  StepSummary advance(float frameTime) { return solver_.advance(frameTime); }
  SettleSummary settle(const SettleOptions& options = {});
  void resetToRest() { solver_.resetToRest(); }
  // Exact checkpoints of the skin (the amplitudes are not part of it: set them separately).
  SpringState saveState() const { return solver_.state(); }
  Status restoreState(const SpringState& state) { return solver_.setState(state); }

  std::vector<glm::vec3> positions() const { return solver_.positions(); }

 private:
  FaceRig(WrinkleMask mask, MaskMesh rest, MuscleRig muscles, SpringSolver solver);
  Status applyForces();

  WrinkleMask mask_;
  MaskMesh rest_;
  MuscleRig muscles_;
  SpringSolver solver_;
  std::vector<double> amplitudes_;
  std::vector<glm::vec3> forces_;
};

}  // namespace mimic
