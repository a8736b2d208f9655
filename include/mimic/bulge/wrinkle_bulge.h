#pragma once
// WrinkleBulge: the wrinkle bulges of Viaud & Yahia 1992, §5.2–5.3, on the sprung mask mesh.
//
// In: the tessellated mask at rest (MaskMesh: a columns × rows grid, each wrinkle a run of grid
// vertices along a row (axis V) or a column (axis U)) and the mask (kind, emphasis, width of
// each wrinkle). create() lays, at every wrinkle vertex W, a cross-section across the furrow:
// the grid line through W perpendicular to the wrinkle, from P0 to P1 about width/2 on each
// side of W (the same vertex count on a side for the whole wrinkle), with the rest arc length
// d_init of each side.
//
// Per frame, apply() takes the deformed mesh (mesh vertex order, mm, after the spring step)
// and, for each side of each section (a half-section from W outward), measures its polyline
// length L and chord d = |W P|, aims for L + taper·max(0, d_real − L) with d_real from eq. 10
// (skin_age.h: age and the wrinkle's emphasis), and solves the paper's segment (solveBulge) in
// the plane spanned by the chord and the surface normal, α in [α_min, α_min + π/2] where α_min
// is the angle of the surface's tangent planes at W and P to the chord. The in-between vertices
// move by C(f) − B(f), f their rest arc-length fraction, C the solved segment and B the segment
// at α_min that models the surface as it is: so a section with nothing to add (below AGE0, not
// compressed) does not move at all, and a bulged one lies on C up to the surface's own detail.
// A short correction then makes the moved polyline's length equal the target (lengthTolerance).
//
// Sign (paper figures 8–9): a wrinkle is a furrow. W stays on the skin and the skin on either
// side of it rolls out along the outward normal, so relative to its rolls the line goes in; the
// reported depth is the rolls' height above the skin they left. Symmetric wrinkles roll on both
// sides (symmetric table). Asymmetric ones (nasolabial, marionette) roll on one side only, the
// overhanging one, with the asymmetric table (steep at W, shallow away from it), and that roll
// takes the whole section's dilatation: for an axis-U wrinkle the side away from the face's
// midline (the cheek), for an axis-V one the upper (+v) side.
//
// Blending: the bulge tapers to nothing at both ends of every wrinkle (smoothstep over
// taperFraction of its length), neighbouring sections of a wrinkle use disjoint vertices, and
// where sections of different wrinkles share a vertex their displacements are averaged with
// weights |Δ|², a continuous stand-in for "the deeper one wins".
//
// Errors: create() returns an Error for bad options or a mesh that does not match the mask;
// apply() leaves positions untouched and says why in BulgeSummary::message for positions of
// the wrong size or bad parameters. Degenerate geometry (coincident or non-finite points, a
// normal along the chord) skips that half-section; no NaN is ever written.
//
// Thread safety: create() is the only costly step (two arc-length tables, a few ms); apply()
// and strain() are const and may run concurrently on different positions.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/bulge/arc_length_table.h"
#include "mimic/bulge/bulge_solver.h"
#include "mimic/bulge/skin_age.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

struct WrinkleBulgeOptions {
  ArcLengthTable::Options symmetricTable = ArcLengthTable::Options::paper3D();
  ArcLengthTable::Options asymmetricTable = ArcLengthTable::Options::asymmetric();
  // The table answer alone: the length correction below makes the result exact, and a
  // polished solve costs about 7 times more.
  BulgeSolverOptions solver = tableOnlySolver();
  // Chords are scaled to this length (mm) before the table is read (S is homogeneous), where
  // the paper grid interpolates to about 0.3 %.
  double solveChord = 10.0;
  // Sections are solved about this far apart along a wrinkle (mm; 0: at every wrinkle
  // vertex); the ones between interpolate their neighbours' profiles.
  double sectionSpacing = 4.0;
  double widthScale = 1.0;  // half-section length = widthScale · width / 2
  // A side needs two grid steps; where those are longer than this × width/2 on average (a
  // mesh too coarse for the wrinkle) that side does not roll.
  double maxSideRatio = 2.5;
  double taperFraction = 0.3;     // of a wrinkle's rest length, at each end; in (0, 0.5]
  double lengthTolerance = 1e-3;  // relative, on each half-section's polyline length
  int maxCorrections = 4;         // secant steps on the offsets' scale, in [0, 20]
  double maxLengthRatio = 2.0;    // targets capped at this × the current length, > 1
  int arcSamples = 8;             // per segment, to place vertices by arc length; >= 4

  Status validate() const;

  static BulgeSolverOptions tableOnlySolver() {
    BulgeSolverOptions o;
    o.polish = false;
    return o;
  }
};

struct BulgeParams {
  double age = 35.0;  // years
  SkinAgeParameters skin;
  std::vector<double> emphasis;  // per mask.wrinkles index, >= 0; empty: each wrinkle's own
};

// One cross-section, as laid out by create() (plain data, for inspection and tests).
struct BulgeCrossSection {
  uint32_t wrinkle = 0;            // index in mask.wrinkles (and MaskMesh::wrinkles)
  uint32_t center = 0;             // the wrinkle vertex W
  std::vector<uint32_t> vertices;  // across the furrow from P0 to P1, W among them
  uint32_t centerIndex = 0;        // position of W in vertices
  double restLength = 0.0;         // polyline arc length P0..P1 on the rest mesh (d_init), mm
  double restChord = 0.0;          // |P0 P1| on the rest mesh, mm
  double taper = 0.0;              // bulge weight in [0, 1], 0 at the wrinkle's ends
  bool rollBelow = true;           // the P0..W side rolls
  bool rollAbove = true;           // the W..P1 side rolls
};

struct WrinkleStrain {
  std::string id;
  // d / d_rest of the cross-section chords |P0 P1| (< 1: compressed across the furrow).
  double meanRatio = 1.0, minRatio = 1.0, maxRatio = 1.0;
};

struct BulgeSummary {
  bool ok = true;
  std::string message;      // why nothing was applied, when !ok
  size_t sections = 0;      // cross-sections with at least one bulged side
  size_t halfSections = 0;  // sides solved
  size_t skipped = 0;       // sides skipped for degenerate geometry
  size_t clamped = 0;       // sides whose target was out of the solver's reach
  size_t verticesMoved = 0;
  double maxDepth = 0.0;             // mm, highest roll above the skin it left
  double maxLengthError = 0.0;       // worst |L_after − target| / target over the solved sides
  int solves = 0;                    // solveBulge calls
  std::vector<double> wrinkleDepth;  // mm, per mask.wrinkles index
};

class WrinkleBulge {
 public:
  static Expected<WrinkleBulge> create(const MaskMesh& rest, const WrinkleMask& mask,
                                       const WrinkleBulgeOptions& options = {});

  // positions: the deformed sprung mesh (mesh order) after the spring step; bulges are added
  // in place.
  BulgeSummary apply(std::vector<glm::vec3>& positions, const BulgeParams& params) const;

  // Compression/stretch across every wrinkle (what the muscle actions cause), from the same
  // cross-sections, one entry per mask wrinkle. Positions of the wrong size give ratios of NaN.
  std::vector<WrinkleStrain> strain(const std::vector<glm::vec3>& positions) const;

  const std::vector<BulgeCrossSection>& crossSections() const { return sections_; }
  const WrinkleBulgeOptions& options() const { return options_; }
  size_t vertexCount() const { return vertexCount_; }

 private:
  struct Half {
    uint32_t section = 0;
    uint32_t begin = 0, count = 0;  // into halfVertex_/halfFraction_/halfSlot_, W first
    uint32_t partner = UINT32_MAX;  // the other side when this one takes the section's excess
    uint32_t from = UINT32_MAX, to = UINT32_MAX;  // solved neighbours it interpolates, if any
    double t = 0.0;                               // between them, by arc length along the line
    double restLength = 0.0;
    bool asymmetric = false;
    bool rolls = true;
  };
  struct Frame;

  WrinkleBulge() = default;
  void assignInterpolation(const std::vector<std::array<uint32_t, 2>>& sectionHalves,
                           const std::vector<double>& along);
  bool frame(const std::vector<glm::vec3>& positions, const Half& h, Frame& f) const;
  static double alphaMin(const Frame& f);

  WrinkleBulgeOptions options_;
  std::vector<BulgeCrossSection> sections_;
  std::vector<std::string> wrinkleIds_;
  std::vector<double> wrinkleEmphasis_;
  std::vector<Half> halves_;
  std::vector<uint32_t> halfVertex_;
  std::vector<double> halfFraction_;
  std::vector<uint32_t> halfSlot_;  // accumulator slot of each in-between vertex
  std::vector<uint32_t> slotVertex_;
  int columns_ = 0, rows_ = 0;
  float normalSign_ = 1.0f;  // orients the grid's (∂u × ∂v) outward
  size_t vertexCount_ = 0;
  // Shared so that copies (Expected, the app's state) stay cheap.
  std::shared_ptr<const ArcLengthTable> symmetric_, asymmetric_;
};

}  // namespace mimic
