#pragma once
// OrbitCamera: the viewport's camera as a user moves it: a point looked at (target), a direction
// (yaw around +Y, 0 = in front on +Z, +90 = the subject's left on +X; pitch raises the eye) and a
// distance. Mouse gestures map to orbit (degrees per pixel), pan (the target slides in the view
// plane so that the point under the cursor follows it) and zoom (distance scaled by a factor).
// Plain maths, no GL. Units: mm and degrees; pitch is kept within (-89, 89).

#include <glm/vec3.hpp>

#include "mimic/anim/scene.h"
#include "mimic/geometry/mesh.h"
#include "mimic/render/camera.h"

namespace mimic {

struct OrbitCamera {
  glm::vec3 target{0.0f};
  float yawDegrees = 0.0f;
  float pitchDegrees = 0.0f;
  float distance = 500.0f;  // mm, > 0
  float fovYDegrees = 30.0f;

  // The scene's camera: its direction and field of view, distance as framed (autoFrame) or as
  // given, looking at the box's centre.
  static OrbitCamera fromScene(const SceneCamera& camera, const Aabb& box, float aspect);

  // Frames the box (its bounding sphere fits the smaller extent), keeping the direction.
  void frameAll(const Aabb& box, float aspect);
  void orbit(float dxPixels, float dyPixels);
  // Moves the target by a drag of (dx, dy) pixels on a viewport `heightPixels` tall.
  void pan(float dxPixels, float dyPixels, float heightPixels);
  // Wheel steps: positive comes closer (each step 10 %).
  void zoom(float steps);

  glm::vec3 eye() const;
  // A render camera, with clip planes that hold a sphere of `radius` mm around the target.
  Camera toCamera(float radius) const;
};

}  // namespace mimic
