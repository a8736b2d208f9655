#include "mimic/mask/wrinkle_mask.h"

#include <cmath>
#include <set>

namespace mimic {

const char* toString(BulgeKind kind) {
  return kind == BulgeKind::Symmetric ? "symmetric" : "asymmetric";
}

std::optional<BulgeKind> bulgeKindFromString(const std::string& s) {
  if (s == "symmetric") return BulgeKind::Symmetric;
  if (s == "asymmetric") return BulgeKind::Asymmetric;
  return std::nullopt;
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
  return {};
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
