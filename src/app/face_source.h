#pragma once
// Shared by the commands that work on "the face": the built-in reference mask, a mask file, or
// the face of a scene (a mask transferred onto a scanned surface by `mimic transfer`).

#include <filesystem>
#include <string>

#include "mimic/anim/scene.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"

namespace mimic::app {

// The mask from `path`, or the built-in reference mask when `path` is empty.
inline Expected<WrinkleMask> loadMaskOrDefault(const std::string& path) {
  if (path.empty()) return referenceMask();
  return loadMask(path);
}

// A scene and the mask of its face (the built-in reference mask when the scene names none).
// face.mesh and face.landmarks, when set, are the scanned surface the mask was transferred to
// and its landmarks; the mask's control grid already lies on that surface.
struct SceneFaceSource {
  std::filesystem::path scenePath;
  Scene scene;
  WrinkleMask mask;
};

// Errors name the scene file (unreadable, invalid) or the mask file it names.
inline Expected<SceneFaceSource> loadSceneFace(const std::filesystem::path& scenePath) {
  Expected<Scene> scene = loadScene(scenePath);
  if (!scene) return scene.error();
  Expected<WrinkleMask> mask = loadMaskOrDefault(scene->face.mask.string());
  if (!mask) return withContext(mask.error(), scenePath.string() + ": /face/mask");
  return SceneFaceSource{scenePath, std::move(*scene), std::move(*mask)};
}

}  // namespace mimic::app
