#pragma once
// WrinkleMask: the paper's reference wrinkle mask (section 3, figure 1) as plain data.
//
// A Cardinal spline surface whose 0-isolines are aligned with the expressive wrinkles of
// Hjortsjo's atlas, plus what lives on it: named wrinkles (each a run of consecutive 0-isoline
// segments of one knot line), named characteristic points in (u, v) (paper section 3.2), and
// the skin parameters that belong to each wrinkle. Everything is expressed in the surface's
// (u, v) so that it follows the mask when the mask is edited or transferred to another face.
//
// Units: millimetres at real human size; right-handed, +Y up, the face looks toward +Z, the
// subject's left is +X (so u grows toward the subject's left and v grows upward).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/cardinal_spline.h"
#include "mimic/util/expected.h"

namespace mimic {

// Paper section 5.2: symmetric wrinkles (forehead) bulge symmetrically about the furrow;
// asymmetric ones (nasolabial fold) have a steep side and a shallow side.
enum class BulgeKind { Symmetric, Asymmetric };

const char* toString(BulgeKind kind);
std::optional<BulgeKind> bulgeKindFromString(const std::string& s);

struct Wrinkle {
  std::string id;
  IsoAxis axis = IsoAxis::V;  // V: along a v = line (horizontal); U: along a u = line
  int line = 0;               // the knot index of that isoline
  int from = 0;               // first knot of the run along the other parameter
  int to = 1;                 // last knot of the run (from < to)
  BulgeKind kind = BulgeKind::Symmetric;
  std::vector<std::string> actions;  // facial actions whose muscles compress this wrinkle
  double emphasis = 1.0;             // scales the wrinkle's age dilatation (paper section 5.2)
  double width = 4.0;                // cross-section width across the furrow, mm
};

struct CharacteristicPoint {
  std::string id;
  glm::dvec2 uv{0.0};
};

// Muscles (paper section 4) live on the mask too, so that they follow it onto any face: each
// facial action is a group of force fields whose attachments are (u, v) points of the mask.
// The formulas of the eight force types are in docs/muscles.md and sim/muscle_rig.h.
enum class ForceType { Linear, Sheet, Sphincter, Pucker, Jaw, Lid, Line, Pressure };

const char* toString(ForceType type);
std::optional<ForceType> forceTypeFromString(const std::string& s);

// An elliptical zone of influence in (u, v): full weight out to `inner` of its radii, then a
// smooth (C1) fall-off to zero at the ellipse.
struct MaskZone {
  glm::dvec2 centre{0.0};
  glm::dvec2 radii{1.0};
  double inner = 0.0;  // in [0, 1)
};

struct ForceField {
  ForceType type = ForceType::Linear;
  glm::dvec2 origin{0.0};  // the fixed end (bone), or the centre of contraction
  glm::dvec2 insertion{
      0.0};  // the moving end; for the jaw the other joint; for a line its 2nd point
  MaskZone zone;
  double strength = 0.0;  // peak force per node at amplitude 1, g mm/s^2 (jaw: g/s^2 per mm)
  double param =
      0.0;  // type-specific: jaw opening (degrees), pucker forward ratio, lid lower share
};

struct FacialAction {
  std::string id;      // stable: "zygomatic_major_l", "jaw_open", ...
  std::string muscle;  // anatomical muscle: "zygomatic_major"
  std::string side;    // "l", "r" or "" (midline or both sides)
  std::string facs;    // FACS action unit ("AU12"), or "" where there is none
  std::vector<ForceField> fields;
};

// Amplitudes a user can set (1 = the muscle's full contraction; above 1 over-drives it).
inline constexpr double kMaxActionAmplitude = 2.0;

// Local skin stiffness: multiplies the springs' k inside the zone (eyelids soft, nose stiff).
struct SkinZone {
  std::string id;
  MaskZone zone;
  double stiffness = 1.0;
};

// An expression preset: action amplitudes (actions not listed stay at 0).
struct Expression {
  std::string id;
  std::vector<std::pair<std::string, double>> amplitudes;
};

struct WrinkleMask {
  std::string name = "mask";
  std::string units = "mm";
  double tension = 0.5;
  ControlGrid grid;
  std::vector<Wrinkle> wrinkles;
  std::vector<CharacteristicPoint> points;
  std::vector<FacialAction> actions;
  std::vector<SkinZone> skin;
  std::vector<Expression> expressions;

  CardinalSurface surface() const { return CardinalSurface(&grid, tension); }

  const Wrinkle* findWrinkle(const std::string& id) const;
  Wrinkle* findWrinkle(const std::string& id);
  const CharacteristicPoint* findPoint(const std::string& id) const;
  const FacialAction* findAction(const std::string& id) const;
  const Expression* findExpression(const std::string& id) const;
  // Ids in mask order (what a scene's "action:<id>" and "emphasis:<id>" targets must name).
  std::vector<std::string> actionIds() const;
  std::vector<std::string> wrinkleIds() const;
};

// Weight of a (u, v) point in a zone, in [0, 1].
double zoneWeight(const MaskZone& zone, glm::dvec2 uv);

// The ids every reference mask must define (Hjortsjo's atlas; `_l` is the subject's left).
const std::vector<std::string>& requiredWrinkleIds();
const std::vector<std::string>& requiredPointIds();

// Structural checks on a mask from outside: grid size, finite points, wrinkle runs inside the
// knot range, unique ids, points inside the domain, emphasis/width ranges; actions with
// fields inside the domain, positive zone radii and bounded strengths; expressions and
// wrinkles naming only defined actions (when the mask defines any).
Status validateMask(const WrinkleMask& mask);

// The run of a wrinkle as (u, v) knot coordinates of its end points.
glm::dvec2 wrinkleStartUv(const Wrinkle& w);
glm::dvec2 wrinkleEndUv(const Wrinkle& w);

// The wrinkle's isoline on the mask surface, `samplesPerSegment` points per knot segment.
std::vector<glm::dvec3> wrinklePolyline(const WrinkleMask& mask, const Wrinkle& w,
                                        int samplesPerSegment = 8);

// Position of a characteristic point on the mask surface.
glm::dvec3 pointPosition(const WrinkleMask& mask, const CharacteristicPoint& p);

}  // namespace mimic
