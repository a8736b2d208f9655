#include "mimic/sim/face_rig.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic {

namespace {

// The interior edges of the triangles with a vertex marked `near`, each once, as (smaller,
// larger) vertex.
std::vector<std::array<uint32_t, 2>> interiorEdgesTouching(const TriMesh& mesh,
                                                           const std::vector<uint8_t>& near) {
  const auto& tris = mesh.triangles;
  const auto edge = [](uint32_t a, uint32_t b) {
    return std::array<uint32_t, 2>{std::min(a, b), std::max(a, b)};
  };
  std::vector<std::array<uint32_t, 2>> all, chosen;
  all.reserve(3 * tris.size());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      all.push_back(edge(t[k], t[(k + 1) % 3]));
      if (near[t[0]] || near[t[1]] || near[t[2]]) chosen.push_back(all.back());
    }
  std::sort(all.begin(), all.end());
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<std::array<uint32_t, 2>> interior;
  for (const auto& e : chosen) {
    const auto range = std::equal_range(all.begin(), all.end(), e);
    if (range.second - range.first == 2) interior.push_back(e);
  }
  return interior;
}

// The interior edges of the triangles within `rings` - 1 rings of the slit's two free rows
// (the triangles that touch them for 1).
std::vector<std::array<uint32_t, 2>> lipHingeEdges(const MaskMesh& mm, int rings) {
  if (!mm.mouth || rings <= 0) return {};
  std::vector<uint8_t> near(mm.mesh.vertexCount(), 0);
  for (int c = mm.mouth->firstColumn; c <= mm.mouth->lastColumn; ++c)
    for (int r : {mm.mouth->row - 1, mm.mouth->row}) near[mm.vertex(c, r)] = 1;
  for (int ring = 1; ring < rings; ++ring) {
    std::vector<uint8_t> grown = near;
    for (const auto& t : mm.mesh.triangles)
      if (near[t[0]] || near[t[1]] || near[t[2]]) grown[t[0]] = grown[t[1]] = grown[t[2]] = 1;
    near = std::move(grown);
  }
  return interiorEdgesTouching(mm.mesh, near);
}

// The groove whose floor mentalis rolls over (FaceRigOptions::grooveHingeRows).
const char* const kGrooveWrinkle = "mentolabial";
// The groove's hinges stop this many rows below the lower lip's free row, leaving the lips to
// their own hinges and contact: up to the free row, the pucker at 2 on the coarse default face
// and the tightener at 2 on the coarse transferred one no longer came to rest within 4 s.
const int kGrooveHingesBelowTheLip = 4;

// The interior edges of the triangles with a vertex under the mouth, from the corner's column
// to corner's, from kGrooveHingesBelowTheLip rows below the lower lip's free row down to `rows`
// rows below the groove's wrinkle, but the grid columns' edges; none without a slit, the
// wrinkle or rows. The groove runs along the rows and its floor rolls over about them; a hinge
// on a column's edge measures the bend about a line across the groove, which that fold does
// not make (with them, 50 % more hinges and the same folds, docs/muscles.md).
std::vector<std::array<uint32_t, 2>> grooveHingeEdges(const MaskMesh& mm, int rows) {
  const WrinkleVertices* groove = mm.findWrinkle(kGrooveWrinkle);
  if (!mm.mouth || !groove || groove->vertices.empty() || rows <= 0) return {};
  int lowest = mm.rows;
  for (const uint32_t v : groove->vertices) lowest = std::min(lowest, int(v) / mm.columns);
  const int top = mm.mouth->row - 1 - kGrooveHingesBelowTheLip;
  if (lowest >= top) return {};
  std::vector<uint8_t> near(mm.mesh.vertexCount(), 0);
  for (int r = std::max(0, lowest - rows); r <= top; ++r)
    for (int c = mm.mouth->firstColumn; c <= mm.mouth->lastColumn; ++c) near[mm.vertex(c, r)] = 1;
  std::vector<std::array<uint32_t, 2>> edges = interiorEdgesTouching(mm.mesh, near);
  // Vertex c + columns r: a column's edge joins indices a row apart.
  const uint32_t step = uint32_t(mm.columns);
  std::erase_if(edges, [step](const std::array<uint32_t, 2>& e) { return e[1] == e[0] + step; });
  return edges;
}

// The lips' hinges and the groove's, each edge once (a lip's where both claim it), and the
// groove's scale on the lips' stiffness.
void hingesOf(const MaskMesh& mm, const FaceRigOptions& o, SpringModelOptions& springs) {
  springs.hingeEdges = lipHingeEdges(mm, o.lipHingeRings);
  springs.hingeScale.clear();
  std::vector<std::array<uint32_t, 2>> groove = grooveHingeEdges(mm, o.grooveHingeRows);
  if (groove.empty()) return;
  std::vector<std::array<uint32_t, 2>> lips = springs.hingeEdges;
  std::sort(lips.begin(), lips.end());
  springs.hingeScale.assign(springs.hingeEdges.size(), 1.0f);
  for (const auto& e : groove)
    if (!std::binary_search(lips.begin(), lips.end(), e)) {
      springs.hingeEdges.push_back(e);
      springs.hingeScale.push_back(float(o.grooveHingeScale));
    }
}

// A rest feedback scaled up at a node (restScale s > 1, a node of more skin than the reference)
// raises its stable-step bound (B + H + s K) / m (B the springs' row sum 2 sum k, H the hinges',
// K = k_r + k_n); its mass times (B + s K) / (B + K) keeps it at most the unscaled node's
// (B + H + K) / m, whatever H, so the face keeps its substep. Statics do not depend on masses.
void keepTheStableStep(SpringModel& m, double feedback) {
  if (m.restScale.empty() || feedback <= 0.0) return;
  std::vector<double> bound(m.vertexCount(), 0.0);
  for (size_t s = 0; s < m.springCount(); ++s) {
    bound[m.springA[s]] += 2.0 * m.stiffness[s];
    bound[m.springB[s]] += 2.0 * m.stiffness[s];
  }
  for (size_t i = 0; i < m.vertexCount(); ++i)
    if (m.restScale[i] > 1.0f)
      m.mass[i] = float(m.mass[i] * (bound[i] + m.restScale[i] * feedback) / (bound[i] + feedback));
}

}  // namespace

const double kRestReferenceArea = 7.5;

Status FaceRigOptions::validate() const {
  if (lipHingeRings < 0 || lipHingeRings > 8) return Error{"lip hinge rings must be in [0, 8]"};
  if (grooveHingeRows < 0 || grooveHingeRows > 16)
    return Error{"groove hinge rows must be in [0, 16]"};
  if (!(grooveHingeScale >= 0.0 && grooveHingeScale <= 10.0))
    return Error{"the groove hinges' scale must be in [0, 10]"};
  if (!(restReferenceArea >= 0.0 && restReferenceArea <= 1000.0))
    return Error{"the rest feedback's reference area must be in [0, 1000] mm^2"};
  if (Status st = tessellation.validate(); !st) return st;
  if (Status st = solver.validate(); !st) return st;
  if (lipContactRows < 0 || lipContactRows > 64)
    return Error{"lip contact rows must be in [0, 64]"};
  // The spring options' per-vertex scales are checked against the mesh in buildSpringModel.
  if (!springs.restScale.empty() && !springs.stiffnessScale.empty() &&
      springs.restScale.size() != springs.stiffnessScale.size())
    return Error{"the spring options' stiffness and rest scales differ in size"};
  return springs.validate(std::max(springs.stiffnessScale.size(), springs.restScale.size()));
}

namespace {

// The lips' contact surfaces: the skin's triangles within `rows` grid rows above the slit (the
// upper lip) and below it (the lower lip), from two columns beyond each corner, where the
// closed skin begins, so that the corners' folds are covered too.
void lipContactSurfaces(const MaskMesh& mm, int rows, SpringModelOptions& springs) {
  springs.contactFirst.clear();
  springs.contactSecond.clear();
  if (!mm.mouth || rows == 0) return;
  const MouthSlit& s = *mm.mouth;
  const int c0 = std::max(0, s.firstColumn - 2), c1 = std::min(mm.columns - 1, s.lastColumn + 2);
  // 1: upper lip, 2: lower lip, per vertex.
  std::vector<uint8_t> side(mm.mesh.vertexCount(), 0);
  for (int c = c0; c <= c1; ++c)
    for (int k = 0; k <= rows; ++k) {
      if (s.row + k < mm.rows) side[mm.vertex(c, s.row + k)] = 1;
      if (s.row - 1 - k >= 0) side[mm.vertex(c, s.row - 1 - k)] = 2;
    }
  for (const auto& t : mm.mesh.triangles) {
    const uint8_t a = side[t[0]];
    if (a == 0 || side[t[1]] != a || side[t[2]] != a) continue;
    (a == 1 ? springs.contactFirst : springs.contactSecond).push_back(t);
  }
}

}  // namespace

Status SettleOptions::validate() const {
  if (!(maxSeconds > 0.0 && maxSeconds <= 600.0)) return Error{"settle time must be in (0, 600] s"};
  if (!(speedTolerance > 0.0 && std::isfinite(speedTolerance)))
    return Error{"settle speed tolerance must be positive"};
  if (!(frameTime > 0.0f && frameTime <= 1.0f)) return Error{"settle frame must be in (0, 1] s"};
  return {};
}

FaceRig::FaceRig(WrinkleMask mask, MaskMesh rest, MuscleRig muscles, SpringSolver solver)
    : mask_(std::move(mask)),
      rest_(std::move(rest)),
      muscles_(std::move(muscles)),
      solver_(std::move(solver)),
      amplitudes_(muscles_.actionCount(), 0.0) {}

Expected<FaceRig> FaceRig::create(const WrinkleMask& mask, const FaceRigOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  Expected<MaskMesh> rest = tessellateMask(mask, options.tessellation);
  if (!rest) return rest.error();
  MuscleRigOptions muscleOptions;
  // The jaw carries the rest feedback's anchor with the skin's own anisotropy.
  const double kr = options.solver.restStiffness, kn = options.solver.restNormalStiffness;
  muscleOptions.jawNormalRatio = kr > 0.0 ? std::min(kn / kr, 1000.0) : 0.0;
  muscleOptions.jawReferenceArea = options.restReferenceArea;
  Expected<MuscleRig> muscles = MuscleRig::create(*rest, mask, muscleOptions);
  if (!muscles) return muscles.error();
  SpringModelOptions springs = options.springs;
  if (options.useSkinZones) springs.stiffnessScale = skinStiffnessScale(*rest, mask);
  lipContactSurfaces(*rest, options.lipContactRows, springs);
  hingesOf(*rest, options, springs);
  if (options.restReferenceArea > 0.0)
    springs.restScale = restAreaScale(rest->mesh, options.restReferenceArea);
  Expected<SpringModel> model = buildSpringModel(rest->mesh, springs);
  if (!model) return model.error();
  if (springs.scaleMassWithStiffness)
    keepTheStableStep(
        *model, double(options.solver.restStiffness) + double(options.solver.restNormalStiffness));
  Expected<SpringSolver> solver = SpringSolver::create(std::move(*model), options.solver);
  if (!solver) return solver.error();
  return FaceRig(mask, std::move(*rest), std::move(*muscles), std::move(*solver));
}

Status FaceRig::setAmplitudes(const std::vector<double>& amplitudes) {
  if (amplitudes.size() != muscles_.actionCount())
    return Error{"got " + std::to_string(amplitudes.size()) + " amplitudes for " +
                 std::to_string(muscles_.actionCount()) + " actions"};
  for (size_t i = 0; i < amplitudes.size(); ++i)
    if (!(amplitudes[i] >= 0.0 && amplitudes[i] <= kMaxActionAmplitude))
      return Error{"amplitude of '" + muscles_.action(i).id + "' must be in [0, " +
                   std::to_string(int(kMaxActionAmplitude)) + "]"};
  amplitudes_ = amplitudes;
  return applyForces();
}

Status FaceRig::setAmplitude(const std::string& action, double amplitude) {
  const std::optional<size_t> k = muscles_.find(action);
  if (!k) return Error{"unknown action '" + action + "' (see `mimic actions`)"};
  std::vector<double> amps = amplitudes_;
  amps[*k] = amplitude;
  return setAmplitudes(amps);
}

Status FaceRig::setExpression(const std::string& expression) {
  Expected<std::vector<double>> amps = muscles_.expressionAmplitudes(expression);
  if (!amps) return amps.error();
  return setAmplitudes(*amps);
}

Status FaceRig::applyForces() {
  muscles_.forces(amplitudes_, forces_);
  return solver_.setExternalForces(forces_);
}

SettleSummary FaceRig::settle(const SettleOptions& options) {
  assert(options.validate().ok());
  SettleSummary s;
  // A few frames first: a node starting at rest has zero speed before the forces act.
  const int minFrames = 3;
  while (s.seconds < options.maxSeconds) {
    solver_.advance(options.frameTime);
    s.seconds += options.frameTime;
    ++s.frames;
    s.maxSpeed = solver_.maxSpeed();
    if (s.frames >= minFrames && s.maxSpeed < options.speedTolerance) {
      s.converged = true;
      break;
    }
  }
  s.springEnergy = solver_.springEnergy();
  return s;
}

}  // namespace mimic
