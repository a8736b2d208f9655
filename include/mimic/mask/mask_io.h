#pragma once
// Reading and writing wrinkle masks as JSON (format "mimic-wrinkle-mask", version 1).
//
// File layout (see docs/reference-mask.md):
//   {"format": "mimic-wrinkle-mask", "version": 1, "name": "...", "units": "mm",
//    "tension": 0.5, "grid": {"nu": N, "nv": M, "points": [[x, y, z], ...]},   // i + nu*j
//    "wrinkles": [{"id", "axis": "u"|"v", "line", "from", "to", "kind", "actions",
//                  "emphasis", "width"}, ...],
//    "points": {"nose_tip": [u, v], ...}}
// Units "cm" and "m" are converted to millimetres on load. Loading reports every problem with
// its JSON path and the source name; unknown versions are refused. Saving is atomic.

#include <filesystem>
#include <string>

#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

inline constexpr int kMaskFormatVersion = 1;

Expected<WrinkleMask> parseMask(const std::string& text, const std::string& sourceName);
Expected<WrinkleMask> loadMask(const std::filesystem::path& path);

std::string serializeMask(const WrinkleMask& mask);
Status saveMask(const std::filesystem::path& path, const WrinkleMask& mask);

// The built-in reference mask (data/masks/reference.json, compiled into the library so that a
// render-farm node needs no data files).
const WrinkleMask& referenceMask();

}  // namespace mimic
