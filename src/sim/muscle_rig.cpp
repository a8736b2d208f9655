#include "mimic/sim/muscle_rig.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

namespace mimic {
namespace {

glm::dvec3 tangential(const glm::dvec3& x, const glm::dvec3& n) {
  return x - glm::dot(x, n) * n;
}

// Unit vector along x, or zero where x vanishes (a node sitting on the muscle's origin).
glm::dvec3 direction(const glm::dvec3& x) {
  const double len = glm::length(x);
  return len > 1e-9 ? x / len : glm::dvec3(0.0);
}

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The mouth opening seen by the jaw: the lower lip's side of the slit (v below the mouth line)
// and how far from the corners, as the share s of the lips that part (1 over the middle half
// of the mouth, 1/2 at the corners, 0 a quarter of the mouth's width beyond them).
struct JawMouth {
  double v = 0.0;        // the mouth line (the upper lip's edge)
  double centreU = 0.0;  // between the corners
  double halfWidth = 1.0;
  double share(double u) const {
    return 1.0 - smoothstep(0.5, 1.5, std::abs(u - centreU) / halfWidth);
  }
};

// Beyond this fraction of the way from the middle to the ends of the opening axis (in u: the
// rami, below the joints) the jaw's weight falls to 0, which it reaches a little past them: the
// skin behind the mandible is the ear's and the neck's, and the mask's far sides must not turn
// with it (the transferred face's lower corners have sliver triangles that any motion turns).
constexpr double kJawJointFadeStart = 0.8;
constexpr double kJawJointFadeEnd = 1.05;

// The jaw moves the skin below the mouth line: a band across the lips in v, fading laterally
// (gently: the skin over the side of the jaw slides back with the bone, and a steep fade along
// that slide compresses it into folds), and gone behind the rami. With a mouth opening, between the
// corners the band becomes a step at the slit: the lower lip rides on the jaw (weight 1) and the
// upper lip stays (0), the two lips parting; it blends back into the band beyond the corners, where
// the cheek is one sheet.
double jawWeight(const ForceField& f, glm::dvec2 uv, const std::optional<JawMouth>& mouth) {
  const MaskZone& z = f.zone;
  double below = 1.0 - smoothstep(z.centre.y - z.radii.y, z.centre.y + z.radii.y, uv.y);
  if (mouth) {
    const double s = mouth->share(uv.x);
    below = s * (uv.y < mouth->v ? 1.0 : 0.0) + (1.0 - s) * below;
  }
  const double across = std::abs(uv.x - z.centre.x);
  const double lateral = 1.0 - smoothstep(std::max(z.inner, 0.0), 1.0, across / z.radii.x);
  const double joint = std::abs(f.origin.x - z.centre.x);
  const double behind =
      joint > 0.0 ? smoothstep(kJawJointFadeStart, kJawJointFadeEnd, across / joint) : 0.0;
  return below * lateral * (1.0 - behind);
}

// A linear muscle's zone swept from its centre (at the insertion) toward the origin by the
// fraction `sweep` of the way, with the weight along the sweep falling linearly toward 0 at the
// origin: a muscle shortening uniformly moves each point of its length in proportion to its
// distance from the bony origin, so the skin between insertion and origin is compressed evenly
// along the whole muscle. A zone around the insertion alone stops the pull over its fall-off
// (a few millimetres ahead of the insertion), and all the compression lands there.
double sweptZoneWeight(const MaskZone& z, glm::dvec2 origin, double sweep, glm::dvec2 uv) {
  if (sweep <= 0.0) return zoneWeight(z, uv);
  const glm::dvec2 q = (uv - z.centre) / z.radii, d = sweep * (origin - z.centre) / z.radii;
  const double dd = glm::dot(d, d);
  const double h = dd > 0.0 ? std::clamp(glm::dot(q, d) / dd, 0.0, 1.0) : 0.0;
  return (1.0 - h * sweep) * zoneWeight(z, z.centre + (q - h * d) * z.radii);
}

// Across a closed sphincter's slit, the fraction of the zone's short radius over which the pull
// across the slit comes in (the lips' and the lids' height).
constexpr double kSlitTaper = 0.35;

// A line field's pull reaches full strength no nearer the line than this (mm).
constexpr double kLineMinReach = 2.0;

struct Node {
  glm::dvec3 p, n;
  glm::dvec2 uv;
};

// A third of the area of the triangles around each vertex (mm^2).
std::vector<double> vertexAreas(const TriMesh& mesh) {
  std::vector<double> area(mesh.vertexCount(), 0.0);
  for (const std::array<uint32_t, 3>& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    const double third = glm::length(glm::cross(b - a, c - a)) / 6.0;
    for (uint32_t v : t) area[v] += third;
  }
  return area;
}

// max(1, area / reference): the default grid's nodes, none above the reference, keep the
// feedback they were calibrated with; only larger ones get more. 1 for a reference of 0.
double flooredAreaScale(double area, double reference) {
  return reference > 0.0 ? std::max(1.0, area / reference) : 1.0;
}

// A Gaussian blur of a per-vertex field over the sprung grid, by arc length along its rows,
// then along its columns (separable), each sample weighted by the length it stands for so that
// a graded grid blurs like a uniform one.
void blurAlong(std::vector<glm::dvec3>& field, const std::vector<glm::vec3>& p,
               const std::vector<uint32_t>& line, double sigma) {
  const size_t n = line.size();
  std::vector<double> s(n, 0.0), ds(n, 0.0);
  for (size_t k = 1; k < n; ++k)
    s[k] = s[k - 1] + glm::length(glm::dvec3(p[line[k]] - p[line[k - 1]]));
  for (size_t k = 0; k < n; ++k) ds[k] = 0.5 * (s[std::min(k + 1, n - 1)] - s[k > 0 ? k - 1 : 0]);
  std::vector<glm::dvec3> out(n, glm::dvec3(0.0));
  const double reach = 3.0 * sigma, inv = 1.0 / (2.0 * sigma * sigma);
  size_t lo = 0;
  for (size_t k = 0; k < n; ++k) {
    while (s[k] - s[lo] > reach) ++lo;
    double total = 0.0;
    for (size_t j = lo; j < n && s[j] - s[k] <= reach; ++j) {
      const double d = s[j] - s[k], w = std::exp(-d * d * inv) * ds[j];
      out[k] += w * field[line[j]];
      total += w;
    }
    if (total > 0.0) out[k] /= total;
  }
  for (size_t k = 0; k < n; ++k) field[line[k]] = out[k];
}

void blurOverGrid(std::vector<glm::dvec3>& field, const MaskMesh& mesh, double sigma,
                  bool alongColumns = true) {
  if (sigma <= 0.0 || mesh.columns < 2 || mesh.rows < 2) return;
  std::vector<uint32_t> line;
  for (int r = 0; r < mesh.rows; ++r) {
    line.clear();
    for (int c = 0; c < mesh.columns; ++c) line.push_back(mesh.vertex(c, r));
    blurAlong(field, mesh.mesh.positions, line, sigma);
  }
  for (int c = 0; alongColumns && c < mesh.columns; ++c) {
    line.clear();
    for (int r = 0; r < mesh.rows; ++r) line.push_back(mesh.vertex(c, r));
    blurAlong(field, mesh.mesh.positions, line, sigma);
  }
}

class FieldBuilder {
 public:
  FieldBuilder(const MaskMesh& rest, const WrinkleMask& mask, const MuscleRigOptions& options)
      : rest_(rest),
        surface_(mask.surface()),
        area_(vertexAreas(rest.mesh)),
        smoothing_(options.fieldSmoothing),
        normalRatio_(options.jawNormalRatio),
        jawReferenceArea_(options.jawReferenceArea) {}

  // A field's strength is a force density: a node carries the force of the skin it stands
  // for (strength * A / kFieldReferenceArea for a node of area A), so the same muscle pulls the
  // same way on a coarse, a fine or a graded mesh. Per-node forces would press 4x harder where
  // a graded grid is 2x finer, around every wrinkle line, and fold the skin there.
  double areaWeight(size_t i) const { return area_[i] / kFieldReferenceArea; }

  static double maxStrength(const FacialAction& a) {
    double m = 0.0;
    for (const ForceField& f : a.fields) m = std::max(m, std::abs(f.strength));
    return m;
  }

  glm::dvec3 at(glm::dvec2 uv) const { return surface_.position(uv.x, uv.y); }
  glm::dvec3 dv(glm::dvec2 uv) const { return surface_.evaluate(uv.x, uv.y).dv; }

  Node node(size_t i) const {
    return {glm::dvec3(rest_.mesh.positions[i]), glm::normalize(glm::dvec3(rest_.mesh.normals[i])),
            glm::dvec2(rest_.mesh.uvs[i])};
  }

  // The force of a linear-in-amplitude field on one node at amplitude 1.
  glm::dvec3 force(const ForceField& f, const Node& x) const {
    const double w = fieldZoneWeight(f, x.uv);
    if (w <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 o = at(f.origin);
    const double s = f.strength * w;
    switch (f.type) {
      case ForceType::Linear: {
        const glm::dvec3 i = at(f.insertion);
        const double c = glm::dot(direction(x.p - o), direction(i - o));
        return s * std::max(0.0, c) * direction(tangential(o - x.p, x.n));
      }
      case ForceType::Sheet: {
        // A sheet contracting uniformly moves each point in proportion to its distance from
        // the fixed origin, so the pull grows from 0 at the origin to full at the insertion:
        // the skin between them is compressed evenly (every forehead line, not just one).
        const glm::dvec3 fibre = at(f.insertion) - o;
        const double t = std::clamp(glm::dot(x.p - o, fibre) / glm::dot(fibre, fibre), 0.0, 1.0);
        return s * t * direction(tangential(-fibre, x.n));
      }
      case ForceType::Sphincter:
        return s * closedRingPull(f, o, x);
      case ForceType::Pucker: {
        // The lips protrude: each node is pushed along its own normal by the share of it that
        // faces the mouth's forward direction (the normal at the ring's centre). The mouth line
        // is a groove whose walls face each other; pushed along their full normals they would
        // close the groove onto itself.
        const glm::dvec3 forward = surface_.evaluate(f.zone.centre.x, f.zone.centre.y).normal;
        const double facing = std::max(0.0, glm::dot(x.n, forward));
        return s * (closedRingPull(f, o, x) + f.param * facing * x.n);
      }
      case ForceType::Lid: {
        // Upper lid (above the fissure) slides down, the lower lid up by its share `param`;
        // the sign changes smoothly over a tenth of the zone's height.
        const double sigma =
            std::clamp((x.uv.y - f.zone.centre.y) / (0.1 * f.zone.radii.y), -1.0, 1.0);
        const double g = sigma > 0.0 ? sigma : f.param * sigma;
        return -s * g * direction(tangential(dv(x.uv), x.n));
      }
      case ForceType::Line: {
        const glm::dvec3 q = closestOnLine(f, x.p);
        const double pull = glm::length(q - x.p) / lineReach(f);
        return s * pull * direction(tangential(q - x.p, x.n));
      }
      case ForceType::Pressure:
        return s * x.n;
      case ForceType::Jaw:
        break;
    }
    return glm::dvec3(0.0);
  }

  // The point of the field's line (through origin and insertion) nearest p.
  glm::dvec3 closestOnLine(const ForceField& f, const glm::dvec3& p) const {
    const glm::dvec3 o = at(f.origin), axis = direction(at(f.insertion) - o);
    return o + glm::dot(p - o, axis) * axis;
  }

  // A sheet contracting toward a line shortens uniformly: each point is drawn in by the same
  // fraction of its distance from the line, full strength at the zone's centre's distance (at
  // least 2 mm). A pull of the same strength at every distance converges all the skin of the
  // zone onto a band beside the line, and folds it there.
  double lineReach(const ForceField& f) const {
    const glm::dvec3 c = at(f.zone.centre);
    return std::max(kLineMinReach, glm::length(closestOnLine(f, c) - c));
  }

  // A ring of muscle around a closed slit (the mouth, the eye) contracting toward its centre.
  // Each point is drawn in by the same fraction of its distance in millimetres (a uniform
  // shortening), so the pull is |P - O| / R of full strength, R the zone's long radius. Where
  // the ring is closed its two halves already touch: the part of the pull across the slit (along
  // v) tapers to zero at the slit, over kSlitTaper of the zone's short radius, and only the pull
  // along the slit (narrowing it) reaches it. Pulling two lips together across a closed mouth
  // line, as a point sink does, folds the skin of the line onto itself.
  glm::dvec3 closedRingPull(const ForceField& f, const glm::dvec3& o, const Node& x) const {
    const SurfacePoint c = surface_.evaluate(f.zone.centre.x, f.zone.centre.y);
    const double longRadius =
        std::max(f.zone.radii.x * glm::length(c.du), f.zone.radii.y * glm::length(c.dv));
    const glm::dvec3 d = tangential(o - x.p, x.n);
    const glm::dvec3 along = direction(tangential(surface_.evaluate(x.uv.x, x.uv.y).du, x.n));
    const glm::dvec3 alongPart = glm::dot(d, along) * along;
    const double across = std::abs(x.uv.y - f.zone.centre.y) / f.zone.radii.y;
    const double taper = smoothstep(0.0, kSlitTaper, across);
    return (alongPart + taper * (d - alongPart)) / longRadius;
  }

  ActionInfluence::Jaw jaw(const ForceField& f) const {
    ActionInfluence::Jaw j;
    const glm::dvec3 left = at(f.origin), right = at(f.insertion);
    j.pivot = 0.5 * (left + right);
    j.axis = direction(right - left);
    j.maxAngle = f.param * M_PI / 180.0;
    // A displacement target against the rest feedback, so per area where the feedback is.
    j.stiffness = f.strength;
    glm::dvec3 centroid(0.0);
    double total = 0.0;
    std::vector<glm::dvec3> weight(rest_.mesh.vertexCount(), glm::dvec3(0.0));
    std::optional<JawMouth> mouth;
    if (rest_.mouth) {
      const double ur = rest_.uSamples[size_t(rest_.mouth->firstColumn)];
      const double ul = rest_.uSamples[size_t(rest_.mouth->lastColumn)];
      // Halfway between the two lips' rows: the upper lip's edge is on the mouth line.
      const double vm = 0.5 * (rest_.vSamples[size_t(rest_.mouth->row)] +
                               rest_.vSamples[size_t(rest_.mouth->row) - 1]);
      mouth = JawMouth{vm, 0.5 * (ur + ul), 0.5 * (ul - ur)};
    }
    for (size_t i = 0; i < weight.size(); ++i) weight[i].x = jawWeight(f, node(i).uv, mouth);
    // Across the lips the jaw's band is the mouth line itself: blurred along the rows only.
    blurOverGrid(weight, rest_, smoothing_, false);
    for (size_t i = 0; i < rest_.mesh.vertexCount(); ++i) {
      const Node x = node(i);
      const double w = weight[i].x;
      if (w <= 1e-6) continue;
      j.vertices.push_back(uint32_t(i));
      j.weights.push_back(float(w));
      const double a = flooredAreaScale(area_[i], jawReferenceArea_);
      j.areaScale.push_back(float(a));
      j.offsets.push_back(glm::vec3(x.p - j.pivot));
      j.normals.push_back(glm::vec3(x.n));
      // The anchor moves with the bone wherever the jaw acts, so the skin's target is P + w D
      // whatever its normal (a part-carried anchor made it depend on each node's normal).
      j.normalStiffness.push_back(float(j.stiffness * normalRatio_ * w * a));
      centroid += w * x.p;
      total += w;
    }
    // Opening must move the jaw's skin down the face, whatever the face's orientation in
    // space. "Up" is the mask's own: bottom to top of its centre column (the local dv at the
    // lips points mostly backward, along the lips' profile).
    if (total > 0.0) {
      const double cu = 0.5 * surface_.uMax();
      const glm::dvec3 up = at({cu, surface_.vMax()}) - at({cu, 0.0});
      const glm::dvec3 motion = glm::cross(j.axis, centroid / total - j.pivot);
      if (glm::dot(motion, up) > 0.0) j.axis = -j.axis;
    }
    return j;
  }

  ActionInfluence build(const FacialAction& a) const {
    ActionInfluence inf;
    const size_t n = rest_.mesh.vertexCount();
    for (const ForceField& f : a.fields)
      if (f.type == ForceType::Jaw) inf.jaws.push_back(jaw(f));
    std::vector<glm::dvec3> density(n, glm::dvec3(0.0));
    bool any = false;
    for (size_t i = 0; i < n; ++i) {
      const Node x = node(i);
      for (const ForceField& f : a.fields)
        if (f.type != ForceType::Jaw) density[i] += force(f, x);
      any = any || density[i] != glm::dvec3(0.0);
    }
    if (!any) return inf;
    // Blurred in each node's own frame: the tangential pull and the push along the normal
    // apart, so a field that slides the skin still slides it after the blur.
    std::vector<glm::dvec3> normalPart(n, glm::dvec3(0.0));
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 nn = node(i).n;
      normalPart[i].x = glm::dot(density[i], nn);
      density[i] -= normalPart[i].x * nn;
    }
    blurOverGrid(density, rest_, smoothing_);
    blurOverGrid(normalPart, rest_, smoothing_);
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 nn = node(i).n;
      density[i] = tangential(density[i], nn) + normalPart[i].x * nn;
    }
    for (size_t i = 0; i < n; ++i) {
      // Below this the blur's far tail: nothing a node would feel, and it keeps actions sparse.
      if (glm::length(density[i]) < 1e-6 * std::max(1.0, maxStrength(a))) continue;
      inf.vertices.push_back(uint32_t(i));
      inf.forces.push_back(glm::vec3(density[i] * areaWeight(i)));
    }
    return inf;
  }

 private:
  const MaskMesh& rest_;
  CardinalSurface surface_;
  std::vector<double> area_;
  double smoothing_;
  double normalRatio_;
  double jawReferenceArea_;
};

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle) {
  // Rodrigues' formula.
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

}  // namespace

Status MuscleRigOptions::validate() const {
  if (!(fieldSmoothing >= 0.0 && fieldSmoothing <= 100.0))
    return Error{"muscle rig: field smoothing must be in [0, 100] mm"};
  if (!(jawNormalRatio >= 0.0 && jawNormalRatio <= 1000.0))
    return Error{"muscle rig: the jaw's normal stiffness ratio must be in [0, 1000]"};
  if (!(jawReferenceArea >= 0.0 && jawReferenceArea <= 1000.0))
    return Error{"muscle rig: the jaw's reference area must be in [0, 1000] mm^2"};
  return {};
}

Expected<MuscleRig> MuscleRig::create(const MaskMesh& rest, const WrinkleMask& mask,
                                      const MuscleRigOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  if (mask.actions.empty()) return Error{"the mask '" + mask.name + "' defines no facial actions"};
  const size_t n = rest.mesh.vertexCount();
  if (rest.mesh.uvs.size() != n || rest.mesh.normals.size() != n)
    return Error{"the sprung mesh needs a (u, v) and a normal per vertex"};
  if (Status st = validateMask(mask); !st) return st.error();
  MuscleRig rig;
  rig.actions_ = mask.actions;
  rig.expressions_ = mask.expressions;
  rig.vertexCount_ = n;
  const FieldBuilder builder(rest, mask, options);
  for (const FacialAction& a : mask.actions) {
    ActionInfluence inf = builder.build(a);
    if (inf.vertices.empty() && inf.jaws.empty())
      return Error{"action '" + a.id + "' reaches no vertex of the mesh"};
    rig.influence_.push_back(std::move(inf));
  }
  return rig;
}

std::optional<size_t> MuscleRig::find(const std::string& id) const {
  for (size_t i = 0; i < actions_.size(); ++i)
    if (actions_[i].id == id) return i;
  return std::nullopt;
}

void MuscleRig::forces(const std::vector<double>& amplitudes, std::vector<glm::vec3>& out) const {
  assert(amplitudes.size() == actions_.size());
  out.assign(vertexCount_, glm::vec3(0.0f));
  for (size_t a = 0; a < actions_.size(); ++a) {
    const double amp =
        std::isfinite(amplitudes[a]) ? std::clamp(amplitudes[a], 0.0, kMaxActionAmplitude) : 0.0;
    if (amp == 0.0) continue;
    const ActionInfluence& inf = influence_[a];
    const float fa = float(amp);
    for (size_t k = 0; k < inf.vertices.size(); ++k) out[inf.vertices[k]] += fa * inf.forces[k];
    for (const ActionInfluence::Jaw& j : inf.jaws) {
      const double angle = amp * j.maxAngle;
      for (size_t k = 0; k < j.vertices.size(); ++k) {
        const glm::dvec3 off(j.offsets[k]);
        const glm::dvec3 delta = rotate(off, j.axis, angle) - off;
        const glm::dvec3 n(j.normals[k]);
        out[j.vertices[k]] +=
            glm::vec3(j.stiffness * double(j.weights[k]) * double(j.areaScale[k]) * delta +
                      double(j.normalStiffness[k]) * glm::dot(n, delta) * n);
      }
    }
  }
}

Expected<std::vector<double>> MuscleRig::expressionAmplitudes(const std::string& id) const {
  for (const Expression& e : expressions_) {
    if (e.id != id) continue;
    std::vector<double> amps(actions_.size(), 0.0);
    for (const auto& [action, amount] : e.amplitudes)
      if (std::optional<size_t> k = find(action)) amps[*k] = amount;
    return amps;
  }
  std::string known;
  for (const Expression& e : expressions_) known += (known.empty() ? "" : ", ") + e.id;
  return Error{"unknown expression '" + id + "' (known: " + known + ")"};
}

double fieldZoneWeight(const ForceField& field, glm::dvec2 uv) {
  if (field.type == ForceType::Linear)
    return sweptZoneWeight(field.zone, field.origin, field.param, uv);
  return zoneWeight(field.zone, uv);
}

std::vector<float> restAreaScale(const TriMesh& mesh, double referenceArea) {
  const std::vector<double> area = vertexAreas(mesh);
  std::vector<float> scale(area.size());
  for (size_t i = 0; i < area.size(); ++i)
    scale[i] = float(flooredAreaScale(area[i], referenceArea));
  return scale;
}

std::vector<float> skinStiffnessScale(const MaskMesh& rest, const WrinkleMask& mask) {
  std::vector<float> scale(rest.mesh.vertexCount(), 1.0f);
  if (mask.skin.empty() || rest.mesh.uvs.size() != scale.size()) return scale;
  for (size_t i = 0; i < scale.size(); ++i) {
    double s = 1.0;
    for (const SkinZone& z : mask.skin)
      s += zoneWeight(z.zone, glm::dvec2(rest.mesh.uvs[i])) * (z.stiffness - 1.0);
    scale[i] = float(std::clamp(s, 0.01, 100.0));
  }
  return scale;
}

}  // namespace mimic
