#pragma once
// Muscles as force fields on the sprung skin (paper section 4: "muscle actions are modeled
// using force fields applied over sprung objects ... eight types of forces or groups of forces
// to model 28 facial actions").
//
// Contract. A MuscleRig is built from a face's rest sprung mesh (MaskMesh: positions, analytic
// normals and the mask's (u, v) per vertex) and the mask whose `actions` define the fields in
// (u, v). Every attachment point is evaluated on that face's own mask surface, so the same
// action works on the default face and on any transferred face. Fields are evaluated once, in
// the rest configuration (material coordinates): a node's force depends on the amplitude of
// each action, not on where the node currently is. That keeps the external force conservative
// and constant within a frame (cheap: a sparse sum per frame), and is what the paper's "force
// fields applied over sprung objects" asks for; the deformations stay in the regime where the
// rest and current directions differ by a few degrees.
//
// The eight field types (formulas in docs/muscles.md; P rest position, n rest normal, T the
// projection onto the tangent plane, w the zone weight, rho the zone's elliptic radius, s the
// strength, O/I the origin/insertion on the surface):
//   linear     F = s w max(0, cos(P-O, I-O)) T(O-P)/|T(O-P)|        vector muscle (Waters);
//              w the zone swept toward the origin by `param` of the way (fieldZoneWeight)
//   sheet      F = s w t T(O-I)/|T(O-I)|, t = clamp((P-O).(I-O)/|I-O|^2, 0, 1)   parallel fibres
//   sphincter  F = s w C,  C = (d_u + tau d_v) / R,  d = T(O-P)     ring around a closed slit
//              (d_u along the slit, d_v across it, tau 0 at the slit and 1 from 0.35 of the
//              short radius, R the zone's long radius in mm)
//   pucker     F = s w (C + param max(0, n.n_c) n)                  ring + protrusion (n_c the
//              normal at the ring's centre)
//   jaw        F = s a w D + s a r w n (n.D),  D = R(axis, amp*param deg)(P-Q) + Q - P   about
//              the opening axis (below the joints: the condyles glide), w a band stepping at a
//              mouth opening, fading laterally; the anchor moves with the bone (r =
//              jawNormalRatio); a = max(1, A / jawReferenceArea) (1 when it is 0)
//   lid        F = -s w g(v) t_v                                    lids close over the eye
//   line       F = s w (dist/D) T(L(P)-P)/|T(L(P)-P)|              contraction toward a line
//              (uniform: D the zone centre's distance from the line, at least 2 mm)
//   pressure   F = s w n                                            bulging muscle belly
// Amplitudes are clamped to [0, kMaxActionAmplitude]; all fields except the jaw are linear in
// their amplitude.
//
// Errors: a mask without actions, a MaskMesh that does not match the mask (no uvs), an action
// whose attachments fall off the surface.

#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

// What one action does at amplitude 1, on this face: sparse per-vertex forces, plus the jaw's
// rotation (not linear in the amplitude, so kept as geometry).
// Fields are blurred over the skin with a Gaussian of this standard deviation (mm, by arc
// length over the sprung grid): a force density that steps from full to nothing over a few
// triangles shears the skin into folds of the triangulation, the real muscle's pull does not.
inline constexpr double kFieldSmoothing = 6.0;
// Field strengths are forces on this much skin (mm^2: what a node of the default grid stands
// for away from the wrinkle lines).
inline constexpr double kFieldReferenceArea = 3.5;

struct ActionInfluence {
  std::vector<uint32_t> vertices;  // mesh order, ascending
  std::vector<glm::vec3> forces;   // at amplitude 1, g mm/s^2

  struct Jaw {
    glm::dvec3 pivot{0.0}, axis{1.0, 0.0, 0.0};  // axis oriented so that opening lowers the chin
    double maxAngle = 0.0;                       // radians at amplitude 1
    double stiffness = 0.0;                      // g/s^2 per mm of displacement
    std::vector<uint32_t> vertices;
    std::vector<float> weights;      // the band's weight w, in [0, 1]
    std::vector<float> areaScale;    // a (see MuscleRigOptions::jawReferenceArea)
    std::vector<glm::vec3> offsets;  // P - pivot
    // Rest normals, and the drive along them per mm (g/s^2) added to stiffness * weight *
    // areaScale.
    std::vector<glm::vec3> normals;
    std::vector<float> normalStiffness;
  };
  std::vector<Jaw> jaws;
};

struct MuscleRigOptions {
  double fieldSmoothing = kFieldSmoothing;  // mm, in [0, 100]; 0 = the fields as authored
  // The jaw moves the skin's anchor with the mandible: it drives the skin along its rest normal
  // this many times harder than along the surface, the rest feedback's own anisotropy
  // (SpringSolverOptions restNormalStiffness / restStiffness, 400 / 20 by default; FaceRig
  // passes its solver's), so the skin follows the bone (its target is P + w D whatever the
  // normals) instead of being held against the tissue it rides on. In [0, 1000].
  double jawNormalRatio = 20.0;
  // The jaw's drive floored per area of skin like the rest feedback (restAreaScale,
  // FaceRigOptions::restReferenceArea, which FaceRig passes): it is a displacement target
  // against that feedback, so it must scale the same way. mm^2, in [0, 1000]; 0: per node.
  double jawReferenceArea = 0.0;
  Status validate() const;
};

class MuscleRig {
 public:
  static Expected<MuscleRig> create(const MaskMesh& rest, const WrinkleMask& mask,
                                    const MuscleRigOptions& options = {});

  size_t actionCount() const { return actions_.size(); }
  size_t vertexCount() const { return vertexCount_; }
  const FacialAction& action(size_t i) const { return actions_[i]; }
  const std::vector<FacialAction>& actions() const { return actions_; }
  std::optional<size_t> find(const std::string& id) const;
  const ActionInfluence& influence(size_t i) const { return influence_[i]; }

  // Sum of every action's field at these amplitudes (one per action, in action order),
  // written to `out` (resized to the vertex count, mesh order).
  void forces(const std::vector<double>& amplitudes, std::vector<glm::vec3>& out) const;

  // Amplitudes of an expression preset of the mask, in action order.
  Expected<std::vector<double>> expressionAmplitudes(const std::string& expression) const;

 private:
  std::vector<FacialAction> actions_;
  std::vector<ActionInfluence> influence_;
  std::vector<Expression> expressions_;
  size_t vertexCount_ = 0;
};

// The zone weight w a field's formula uses at (u, v), in [0, 1]: the zone's ellipse, except for a
// linear muscle with param p > 0, whose zone is swept from its centre toward the origin by p of
// the way, the weight along the sweep falling linearly from 1 at the centre toward 0 at the
// origin (a uniformly shortening muscle, docs/muscles.md).
double fieldZoneWeight(const ForceField& field, glm::dvec2 uv);

// Each vertex's area of skin A (a third of its triangles' area) as max(1, A / referenceArea):
// the rest feedback's floored scale (FaceRigOptions::restReferenceArea); all ones for 0.
std::vector<float> restAreaScale(const TriMesh& mesh, double referenceArea);

// Per-vertex multipliers of the spring stiffness from the mask's skin zones
// (1 + sum_z w_z (k_z - 1), clamped to [0.01, 100]); all ones for a mask without zones.
std::vector<float> skinStiffnessScale(const MaskMesh& rest, const WrinkleMask& mask);

}  // namespace mimic
