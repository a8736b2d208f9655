#pragma once
// Shared by the commands that work on "the face": the built-in reference mask or a mask file.

#include <string>

#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"

namespace mimic::app {

// The mask from `path`, or the built-in reference mask when `path` is empty.
inline Expected<WrinkleMask> loadMaskOrDefault(const std::string& path) {
  if (path.empty()) return referenceMask();
  return loadMask(path);
}

}  // namespace mimic::app
