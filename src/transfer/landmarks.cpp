#include "mimic/transfer/landmarks.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <glm/geometric.hpp>

#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"

namespace mimic {

using Json = JsonReader::Json;

const glm::dvec3* Landmarks::find(const std::string& id) const {
  for (size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == id) return &positions[i];
  return nullptr;
}

const std::vector<std::string>& essentialLandmarkIds() {
  static const std::vector<std::string> ids = {"eye_outer_l",    "eye_inner_l", "eye_inner_r",
                                               "eye_outer_r",    "nose_tip",    "mouth_corner_l",
                                               "mouth_corner_r", "chin",        "forehead_top"};
  return ids;
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {

std::string closestId(const std::string& id) {
  std::string best;
  size_t bestDistance = SIZE_MAX;
  for (const std::string& valid : requiredPointIds()) {
    const size_t d = editDistance(id, valid);
    if (d < bestDistance) {
      bestDistance = d;
      best = valid;
    }
  }
  return best;
}

double unitScale(JsonReader& r, const Json& root) {
  auto it = root.find("units");
  if (it == root.end()) return 1.0;
  if (it->is_number()) {
    const double s = it->get<double>();
    if (std::isfinite(s) && s > 0.0) return s;
    r.fail("/units", "must be a positive number of millimetres per unit");
    return 1.0;
  }
  if (it->is_string()) {
    const std::string u = it->get<std::string>();
    if (u == "mm") return 1.0;
    if (u == "cm") return 10.0;
    if (u == "m") return 1000.0;
    r.fail("/units", "must be \"mm\", \"cm\", \"m\" or a number of millimetres, not \"" + u + "\"");
    return 1.0;
  }
  r.fail("/units", "must be a string or a number");
  return 1.0;
}

}  // namespace

Status checkLandmarks(const Landmarks& lm, const LandmarkGeometryOptions& options) {
  std::string missing;
  for (const std::string& id : essentialLandmarkIds())
    if (!lm.find(id)) missing += (missing.empty() ? "" : ", ") + id;
  if (!missing.empty())
    return Error{lm.source + ": /landmarks: missing required landmarks: " + missing};

  glm::dvec3 centroid(0.0);
  for (const glm::dvec3& p : lm.positions) centroid += p;
  centroid /= double(lm.positions.size());
  double extent = 0.0;
  size_t far = 0;
  for (size_t i = 0; i < lm.positions.size(); ++i) {
    const double d = glm::length(lm.positions[i] - centroid);
    if (d > extent) {
      extent = d;
      far = i;
    }
  }
  if (!(extent > 0.0))
    return Error{lm.source + ": /landmarks: degenerate: all landmarks at the same place"};
  for (size_t i = 0; i < lm.positions.size(); ++i)
    for (size_t j = i + 1; j < lm.positions.size(); ++j)
      if (glm::length(lm.positions[i] - lm.positions[j]) < options.minSeparation * extent)
        return Error{lm.source + ": /landmarks: degenerate: " + lm.ids[i] + " and " + lm.ids[j] +
                     " coincide"};
  // Collinearity: the line through the landmark farthest from the centroid and the centroid;
  // when every landmark lies within minThickness * extent of it, nothing pins the other axis.
  const glm::dvec3 dir = glm::normalize(lm.positions[far] - centroid);
  double thickness = 0.0;
  for (const glm::dvec3& p : lm.positions) {
    const glm::dvec3 q = p - centroid;
    thickness = std::max(thickness, glm::length(q - glm::dot(q, dir) * dir));
  }
  if (thickness < options.minThickness * extent)
    return Error{lm.source + ": /landmarks: degenerate: all landmarks lie nearly on one line"};
  return Status::success();
}

Expected<Landmarks> parseLandmarks(const std::string& text, const std::string& sourceName) {
  JsonReader r(sourceName);
  Expected<Json> root = r.parse(text);
  if (!root) return root.error();
  if (!root->is_object()) return Error{sourceName + ": /: must be an object"};
  const double scale = unitScale(r, *root);
  const Json* lms = r.object(*root, "", "landmarks");
  Landmarks out;
  out.source = sourceName;
  if (lms) {
    std::vector<std::pair<std::string, glm::dvec3>> read;
    for (auto it = lms->begin(); it != lms->end(); ++it) {
      const std::string at = JsonReader::path("/landmarks", it.key());
      const auto& valid = requiredPointIds();
      if (std::find(valid.begin(), valid.end(), it.key()) == valid.end()) {
        r.fail(at, "unknown landmark id \"" + it.key() + "\" (did you mean \"" +
                       closestId(it.key()) + "\"?)");
        continue;
      }
      double v[3];
      if (r.vector(it.value(), at, 3, v)) {
        const glm::dvec3 p = glm::dvec3(v[0], v[1], v[2]) * scale;
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
          r.fail(at, "is out of range once converted to millimetres");
          continue;
        }
        read.emplace_back(it.key(), p);
      }
    }
    for (const std::string& id : requiredPointIds())
      for (const auto& [key, p] : read)
        if (key == id) {
          out.ids.push_back(id);
          out.positions.push_back(p);
        }
  }
  if (!r.ok()) return r.summary();
  Status s = checkLandmarks(out);
  if (!s) return s.error();
  return out;
}

Expected<Landmarks> loadLandmarks(const std::filesystem::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseLandmarks(*text, path.string());
}

std::string serializeLandmarks(const Landmarks& lm) {
  Json root;
  root["units"] = "mm";
  Json l = Json::object();
  for (size_t i = 0; i < lm.ids.size(); ++i)
    l[lm.ids[i]] = {lm.positions[i].x, lm.positions[i].y, lm.positions[i].z};
  root["landmarks"] = std::move(l);
  return root.dump(2) + "\n";
}

}  // namespace mimic
