#include "mimic/render/scene_view.h"

#include <algorithm>
#include <cassert>

#include <glm/geometric.hpp>

namespace mimic {

Camera sceneCamera(const SceneCamera& camera, const Aabb& face, float aspect) {
  FramingOptions framing;
  framing.yawDegrees = float(camera.yawDegrees);
  framing.pitchDegrees = float(camera.pitchDegrees);
  framing.fovYDegrees = float(camera.fovYDegrees);
  assert(framing.validate(nullptr) && aspect > 0.0f);
  Camera out = frameBox(face, aspect, framing);
  if (camera.autoFrame) return out;
  // Same direction and up as the framed camera, at the scene's distance.
  const float distance = float(camera.distance);
  const float radius = std::max(0.5f * glm::length(face.size()), 1e-3f);
  out.eye = out.target + distance * glm::normalize(out.eye - out.target);
  out.nearPlane = std::max(distance - 1.5f * radius, 0.01f * distance);
  out.farPlane = distance + 1.5f * radius;
  return out;
}

Lights sceneLights(const SceneLights& lights) {
  Lights out;  // the renderer's rig: colours, rim, ambient
  out.key.direction = glm::vec3(lights.key.direction);
  out.key.intensity = float(lights.key.intensity);
  out.fill.direction = glm::vec3(lights.fill.direction);
  out.fill.intensity = float(lights.fill.intensity);
  out.cameraRelative = true;  // the scene's directions are in camera space
  return out;
}

}  // namespace mimic
