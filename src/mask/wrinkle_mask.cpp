#include "mimic/mask/wrinkle_mask.h"

#include <cmath>
#include <set>

#include <glm/geometric.hpp>

namespace mimic {

const char* toString(BulgeKind kind) {
  return kind == BulgeKind::Symmetric ? "symmetric" : "asymmetric";
}

std::optional<BulgeKind> bulgeKindFromString(const std::string& s) {
  if (s == "symmetric") return BulgeKind::Symmetric;
  if (s == "asymmetric") return BulgeKind::Asymmetric;
  return std::nullopt;
}

const char* toString(ForceType type) {
  switch (type) {
    case ForceType::Linear:
      return "linear";
    case ForceType::Sheet:
      return "sheet";
    case ForceType::Sphincter:
      return "sphincter";
    case ForceType::Pucker:
      return "pucker";
    case ForceType::Jaw:
      return "jaw";
    case ForceType::Lid:
      return "lid";
    case ForceType::Line:
      return "line";
    case ForceType::Pressure:
      return "pressure";
  }
  return "linear";
}

std::optional<ForceType> forceTypeFromString(const std::string& s) {
  for (ForceType t : {ForceType::Linear, ForceType::Sheet, ForceType::Sphincter, ForceType::Pucker,
                      ForceType::Jaw, ForceType::Lid, ForceType::Line, ForceType::Pressure})
    if (s == toString(t)) return t;
  return std::nullopt;
}

double zoneWeight(const MaskZone& zone, glm::dvec2 uv) {
  const glm::dvec2 q = (uv - zone.centre) / zone.radii;
  const double r = std::sqrt(q.x * q.x + q.y * q.y);
  if (r >= 1.0) return 0.0;
  if (r <= zone.inner) return 1.0;
  const double s = (r - zone.inner) / (1.0 - zone.inner);
  return 1.0 - s * s * (3.0 - 2.0 * s);
}

const FacialAction* WrinkleMask::findAction(const std::string& id) const {
  for (const FacialAction& a : actions)
    if (a.id == id) return &a;
  return nullptr;
}

const Expression* WrinkleMask::findExpression(const std::string& id) const {
  for (const Expression& e : expressions)
    if (e.id == id) return &e;
  return nullptr;
}

std::vector<std::string> WrinkleMask::actionIds() const {
  std::vector<std::string> ids;
  for (const FacialAction& a : actions) ids.push_back(a.id);
  return ids;
}

std::vector<std::string> WrinkleMask::wrinkleIds() const {
  std::vector<std::string> ids;
  for (const Wrinkle& w : wrinkles) ids.push_back(w.id);
  return ids;
}

const Wrinkle* WrinkleMask::findWrinkle(const std::string& id) const {
  for (const Wrinkle& w : wrinkles)
    if (w.id == id) return &w;
  return nullptr;
}

Wrinkle* WrinkleMask::findWrinkle(const std::string& id) {
  for (Wrinkle& w : wrinkles)
    if (w.id == id) return &w;
  return nullptr;
}

const CharacteristicPoint* WrinkleMask::findPoint(const std::string& id) const {
  for (const CharacteristicPoint& p : points)
    if (p.id == id) return &p;
  return nullptr;
}

const std::vector<std::string>& requiredWrinkleIds() {
  static const std::vector<std::string> ids = {"forehead_1",
                                               "forehead_2",
                                               "forehead_3",
                                               "forehead_4",
                                               "glabella_vertical_l",
                                               "glabella_vertical_r",
                                               "glabella_transverse",
                                               "crows_feet_l_1",
                                               "crows_feet_l_2",
                                               "crows_feet_l_3",
                                               "crows_feet_r_1",
                                               "crows_feet_r_2",
                                               "crows_feet_r_3",
                                               "lower_eyelid_l",
                                               "lower_eyelid_r",
                                               "bunny_l",
                                               "bunny_r",
                                               "nasolabial_l",
                                               "nasolabial_r",
                                               "marionette_l",
                                               "marionette_r",
                                               "mentolabial",
                                               "perioral_upper_l",
                                               "perioral_upper_r"};
  return ids;
}

const std::vector<std::string>& requiredPointIds() {
  static const std::vector<std::string> ids = {
      "eye_outer_l",   "eye_inner_l",   "eye_inner_r", "eye_outer_r",    "nasion",
      "nose_tip",      "nose_wing_l",   "nose_wing_r", "mouth_corner_l", "mouth_corner_r",
      "upper_lip_mid", "lower_lip_mid", "chin",        "forehead_top",   "temple_l",
      "temple_r",      "jaw_angle_l",   "jaw_angle_r"};
  return ids;
}

namespace {

bool finite(const glm::dvec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

Status checkWrinkle(const WrinkleMask& mask, const Wrinkle& w) {
  const std::string where = "wrinkle '" + w.id + "'";
  if (w.id.empty()) return Error{"a wrinkle has an empty id"};
  const int lineMax = w.axis == IsoAxis::U ? mask.grid.patchesU() : mask.grid.patchesV();
  const int runMax = w.axis == IsoAxis::U ? mask.grid.patchesV() : mask.grid.patchesU();
  if (w.line < 0 || w.line > lineMax)
    return Error{where + ": line " + std::to_string(w.line) + " is outside 0.." +
                 std::to_string(lineMax)};
  if (w.from < 0 || w.to > runMax || w.from >= w.to)
    return Error{where + ": run " + std::to_string(w.from) + ".." + std::to_string(w.to) +
                 " is not an increasing range inside 0.." + std::to_string(runMax)};
  if (!std::isfinite(w.emphasis) || w.emphasis < 0.0 || w.emphasis > 10.0)
    return Error{where + ": emphasis must be a number in [0, 10]"};
  if (!std::isfinite(w.width) || w.width <= 0.0 || w.width > 50.0)
    return Error{where + ": width must be in (0, 50] mm"};
  return {};
}

bool insideDomain(const ControlGrid& g, glm::dvec2 uv) {
  return std::isfinite(uv.x) && std::isfinite(uv.y) && uv.x >= 0 && uv.x <= g.patchesU() &&
         uv.y >= 0 && uv.y <= g.patchesV();
}

Status checkZone(const ControlGrid& g, const MaskZone& z, const std::string& where) {
  if (!insideDomain(g, z.centre)) return Error{where + ": zone centre lies outside the domain"};
  if (!(z.radii.x > 1e-3 && z.radii.y > 1e-3 && z.radii.x <= 1e3 && z.radii.y <= 1e3))
    return Error{where + ": zone radii must be in (0.001, 1000]"};
  if (!(z.inner >= 0.0 && z.inner < 1.0)) return Error{where + ": zone inner must be in [0, 1)"};
  return {};
}

Status checkField(const ControlGrid& g, const ForceField& f, const std::string& where) {
  if (!insideDomain(g, f.origin) || !insideDomain(g, f.insertion))
    return Error{where + ": origin and insertion must lie inside the parameter domain"};
  if (Status st = checkZone(g, f.zone, where); !st) return st;
  if (!(f.strength >= 0.0 && f.strength <= 1e5))
    return Error{where + ": strength must be in [0, 100000]"};
  double maxParam = 0.0;
  switch (f.type) {
    case ForceType::Jaw:
      maxParam = 60.0;
      break;  // degrees of opening
    case ForceType::Pucker:
      maxParam = 10.0;
      break;  // forward push per unit of contraction
    case ForceType::Lid:
      maxParam = 1.0;
      break;  // the lower lid's share
    case ForceType::Linear:
      maxParam = 1.0;
      break;  // how far the zone is swept toward the origin
    default:
      maxParam = 1e3;
      break;  // unused
  }
  if (!(f.param >= 0.0 && f.param <= maxParam))
    return Error{where + ": param must be in [0, " + std::to_string(int(maxParam)) + "] for a " +
                 toString(f.type) + " field"};
  const bool needsTwoPoints = f.type == ForceType::Linear || f.type == ForceType::Sheet ||
                              f.type == ForceType::Jaw || f.type == ForceType::Line;
  if (needsTwoPoints && glm::length(f.origin - f.insertion) < 1e-6)
    return Error{where + ": origin and insertion coincide"};
  return {};
}

Status checkActions(const WrinkleMask& mask) {
  std::set<std::string> ids;
  for (const FacialAction& a : mask.actions) {
    const std::string where = "action '" + a.id + "'";
    if (a.id.empty()) return Error{"an action has an empty id"};
    if (!ids.insert(a.id).second) return Error{"action id '" + a.id + "' is used twice"};
    if (a.side != "l" && a.side != "r" && !a.side.empty())
      return Error{where + ": side must be \"l\", \"r\" or \"\""};
    if (a.fields.empty() || a.fields.size() > 16)
      return Error{where + ": needs between 1 and 16 force fields"};
    for (size_t k = 0; k < a.fields.size(); ++k)
      if (Status st = checkField(mask.grid, a.fields[k], where + " field " + std::to_string(k));
          !st)
        return st;
  }
  for (const SkinZone& z : mask.skin) {
    if (Status st = checkZone(mask.grid, z.zone, "skin zone '" + z.id + "'"); !st) return st;
    if (!(z.stiffness >= 0.01 && z.stiffness <= 100.0))
      return Error{"skin zone '" + z.id + "': stiffness must be in [0.01, 100]"};
  }
  ids.clear();
  for (const Expression& e : mask.expressions) {
    if (e.id.empty()) return Error{"an expression has an empty id"};
    if (!ids.insert(e.id).second) return Error{"expression id '" + e.id + "' is used twice"};
    for (const auto& [action, amount] : e.amplitudes) {
      if (!mask.findAction(action))
        return Error{"expression '" + e.id + "' uses unknown action '" + action + "'"};
      if (!(amount >= 0.0 && amount <= kMaxActionAmplitude))
        return Error{"expression '" + e.id + "': amplitude of '" + action + "' must be in [0, 2]"};
    }
  }
  if (!mask.actions.empty())
    for (const Wrinkle& w : mask.wrinkles)
      for (const std::string& action : w.actions)
        if (!mask.findAction(action))
          return Error{"wrinkle '" + w.id + "' names unknown action '" + action + "'"};
  return {};
}

}  // namespace

Status validateMask(const WrinkleMask& mask) {
  const ControlGrid& g = mask.grid;
  if (g.nu < 4 || g.nv < 4)
    return Error{"control grid is " + std::to_string(g.nu) + "x" + std::to_string(g.nv) +
                 ", it needs at least 4x4 points"};
  if (g.points.size() != size_t(g.nu) * size_t(g.nv))
    return Error{"control grid declares " + std::to_string(g.nu) + "x" + std::to_string(g.nv) +
                 " points but has " + std::to_string(g.points.size())};
  for (size_t k = 0; k < g.points.size(); ++k)
    if (!finite(g.points[k]))
      return Error{"control point " + std::to_string(k) + " has a non-finite coordinate"};
  if (!std::isfinite(mask.tension) || mask.tension <= 0.0 || mask.tension > 2.0)
    return Error{"tension must be in (0, 2]"};
  std::set<std::string> ids;
  for (const Wrinkle& w : mask.wrinkles) {
    if (Status st = checkWrinkle(mask, w); !st) return st;
    if (!ids.insert(w.id).second) return Error{"wrinkle id '" + w.id + "' is used twice"};
  }
  ids.clear();
  for (const CharacteristicPoint& p : mask.points) {
    if (p.id.empty()) return Error{"a characteristic point has an empty id"};
    if (!ids.insert(p.id).second) return Error{"point id '" + p.id + "' is used twice"};
    if (!std::isfinite(p.uv.x) || !std::isfinite(p.uv.y) || p.uv.x < 0 || p.uv.x > g.patchesU() ||
        p.uv.y < 0 || p.uv.y > g.patchesV())
      return Error{"point '" + p.id + "' lies outside the parameter domain"};
  }
  return checkActions(mask);
}

glm::dvec2 wrinkleStartUv(const Wrinkle& w) {
  return w.axis == IsoAxis::U ? glm::dvec2(w.line, w.from) : glm::dvec2(w.from, w.line);
}

glm::dvec2 wrinkleEndUv(const Wrinkle& w) {
  return w.axis == IsoAxis::U ? glm::dvec2(w.line, w.to) : glm::dvec2(w.to, w.line);
}

std::vector<glm::dvec3> wrinklePolyline(const WrinkleMask& mask, const Wrinkle& w,
                                        int samplesPerSegment) {
  const int samples = (w.to - w.from) * samplesPerSegment + 1;
  return mask.surface().isoline(w.axis, w.line, w.from, w.to, samples);
}

glm::dvec3 pointPosition(const WrinkleMask& mask, const CharacteristicPoint& p) {
  return mask.surface().position(p.uv.x, p.uv.y);
}

}  // namespace mimic
