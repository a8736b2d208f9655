#pragma once
// Landmarks: the characteristic points of a new face (paper section 3.2), picked by the user
// or a detector, onto which the reference mask's characteristic points are moved.
//
// File format (JSON):
//   {"units": "mm", "landmarks": {"nose_tip": [x, y, z], "chin": [x, y, z], ...}}
// `units` is optional ("mm" by default): "mm", "cm", "m" or a positive number of millimetres
// per unit. Positions are converted to millimetres. Ids are the reference mask's
// characteristic-point ids (requiredPointIds() in wrinkle_mask.h); the essential ones
// (essentialLandmarkIds(): eye corners, nose tip, mouth corners, chin, forehead top) must be
// present, the others may be absent.
//
// Errors (Expected, every problem with its JSON path, one per line): invalid JSON, wrong
// types, non-finite coordinates, an unknown id (named, with the closest valid id suggested),
// missing essential ids (all listed), and degenerate configurations: two landmarks at the same
// place, or all landmarks nearly on one line (no 2D chart can be pinned by them).

#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/util/expected.h"

namespace mimic {

struct Landmarks {
  std::string source;                 // file name or the caller's source name, for messages
  std::vector<std::string> ids;       // in requiredPointIds() order, only those present
  std::vector<glm::dvec3> positions;  // mm, parallel to ids

  size_t size() const { return ids.size(); }
  const glm::dvec3* find(const std::string& id) const;
};

// The ids a landmark file must define.
const std::vector<std::string>& essentialLandmarkIds();

// Thresholds of the degeneracy test, relative to the landmarks' extent (largest distance of a
// landmark to their centroid).
struct LandmarkGeometryOptions {
  double minSeparation = 1e-3;  // two landmarks closer than this * extent coincide
  double minThickness = 0.02;   // all landmarks within this * extent of one line: collinear
};

// Essential ids present, no coincident pair, not collinear; messages start with lm.source.
Status checkLandmarks(const Landmarks& landmarks, const LandmarkGeometryOptions& options = {});

Expected<Landmarks> parseLandmarks(const std::string& text, const std::string& sourceName);
Expected<Landmarks> loadLandmarks(const std::filesystem::path& path);

// Serialises in the format above (units "mm"); parseLandmarks reads it back exactly.
std::string serializeLandmarks(const Landmarks& landmarks);

// Edit distance, used to suggest the closest valid id.
size_t editDistance(const std::string& a, const std::string& b);

}  // namespace mimic
