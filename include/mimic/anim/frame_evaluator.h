#pragma once
// FrameEvaluator: a scene's frames, computed as the paper's animation system does (§4 end,
// §5.3: "given the temporal animation graphs and the elasticity parameters of the skin, the
// geometry of a face is automatically re-computed at each frame"). For frame n:
//   channels at t = n / fps  ->  action amplitudes, age, wrinkle emphases
//   amplitudes  ->  muscle force fields  ->  the sprung skin advanced one frame (eq. 9)
//   skin + age + emphases  ->  wrinkle bulges (eq. 10)  ->  area-weighted normals.
//
// Determinism. The skin's state at frame n is a function of the scene and n alone: the shot
// starts at scene.frameStart with the skin settled at rest under that frame's forces (a fixed
// settle loop), and every later frame is reached by advancing exactly one frame (1 / fps) at a
// time. Asking for frame n first simulates, without bulges, every frame between the state held
// and n (warm-up); asking for an earlier frame restarts from the latest checkpoint at or before
// it (exact solver states kept every checkpointInterval frames) or from the start. So the bytes
// of a frame never depend on which frames were asked for before: a farm task that renders
// frames 40-60 alone gets the same frame 40 as a run of the whole shot. Arithmetic is
// single-threaded in a fixed order; the same build and scene give the same bytes.
//
// Channel values are clamped to what the models accept: action amplitudes to
// [0, kMaxActionAmplitude] (a bezier may overshoot its keys), age and emphasis to >= 0;
// FrameResult counts the clamped amplitudes.
//
// Contract: create() validates the options, the scene (validateScene) and its channel targets
// against the mask's actions and wrinkles, and builds the rig and the bulge model (costly:
// tessellation, spring model, arc-length tables; tens of milliseconds). evaluate() fails only
// for a frame before scene.frameStart (frames after frameEnd are allowed: the curves
// extrapolate). One evaluator is used by one thread at a time; it holds no global state.

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/anim/scene.h"
#include "mimic/bulge/wrinkle_bulge.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/sim/face_rig.h"
#include "mimic/sim/spring_solver.h"
#include "mimic/util/expected.h"

namespace mimic {

struct FrameEvaluatorOptions {
  TessellationOptions tessellation;  // the sprung mesh (the default is `mimic export-face`'s)
  WrinkleBulgeOptions bulge;
  bool bulges = true;           // false: the simulated skin alone
  SettleOptions settle;         // the first frame's settle
  int checkpointInterval = 24;  // frames between kept solver states; 0 = keep none
  Status validate() const;
};

// Wall-clock seconds spent on one frame, per stage (warm-up frames count as simulation).
struct FrameTimings {
  double simulation = 0.0;
  double bulge = 0.0;
  double normals = 0.0;
};

struct FrameResult {
  int frame = 0;
  double time = 0.0;                 // seconds, frame / fps
  ChannelValues values;              // as evaluated, after clamping
  std::vector<double> amplitudes;    // per mask action (mask order), after clamping
  size_t clampedAmplitudes = 0;      // channels whose value was outside the allowed range
  std::vector<glm::vec3> positions;  // mesh order, mm: the skin plus its bulges
  std::vector<glm::vec3> normals;    // unit, area-weighted, from positions
  int warmupFrames = 0;              // frames simulated to reach this one, not returned
  bool restarted = false;            // the state was rewound (checkpoint or start)
  bool unstable = false;             // a frame hit the solver's substep limit
  BulgeSummary bulge;                // ok and empty when bulges are off
  FrameTimings timings;
};

class FrameEvaluator {
 public:
  static Expected<FrameEvaluator> create(const Scene& scene, const WrinkleMask& mask,
                                         const FrameEvaluatorOptions& options = {});

  // Frame n into `out` (its vectors are reused). Error for n < scene.frameStart.
  Status evaluate(int frame, FrameResult* out);
  Expected<FrameResult> evaluate(int frame);

  // The rest (undeformed) sprung mesh: its triangles are every frame's triangles, its vertex
  // order every frame's vertex order.
  const MaskMesh& restMesh() const { return rig_.restMesh(); }
  // A TriMesh of one result: the rest mesh's triangles and uvs with the result's positions and
  // normals, ready for the renderer or an exporter.
  void meshOf(const FrameResult& result, TriMesh* mesh) const;

  const Scene& scene() const { return scene_; }
  const FaceRig& rig() const { return rig_; }
  const FrameEvaluatorOptions& options() const { return options_; }
  // The frame whose state the solver holds; frameStart - 1 before the first evaluation.
  int simulatedFrame() const { return simulated_; }

 private:
  struct Checkpoint {
    int frame = 0;
    SpringState state;
  };

  FrameEvaluator(Scene scene, FrameEvaluatorOptions options, FaceRig rig,
                 std::optional<WrinkleBulge> bulge);
  // The channels at `frame`, clamped, into out->values / amplitudes / clampedAmplitudes.
  void evaluateChannelsAt(int frame, FrameResult* out) const;
  void rewindTo(int frame);
  // Simulates from the state held to `frame`; false if a frame hit the substep limit.
  bool simulateTo(int frame, FrameResult* out);
  void keepCheckpoint();

  Scene scene_;
  FrameEvaluatorOptions options_;
  FaceRig rig_;
  std::optional<WrinkleBulge> bulge_;  // unset when bulges are off
  SkinAgeParameters ageModel_;
  int simulated_ = 0;
  std::vector<Checkpoint> checkpoints_;  // ascending frames
};

}  // namespace mimic
