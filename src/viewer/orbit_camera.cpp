#include "mimic/viewer/orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

namespace mimic {

namespace {

constexpr float kMaxPitch = 89.0f;
constexpr float kDegreesPerPixel = 0.4f;

glm::vec3 direction(float yawDegrees, float pitchDegrees) {
  const float yaw = glm::radians(yawDegrees), pitch = glm::radians(pitchDegrees);
  return {std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
}

}  // namespace

OrbitCamera OrbitCamera::fromScene(const SceneCamera& camera, const Aabb& box, float aspect) {
  OrbitCamera c;
  c.yawDegrees = float(camera.yawDegrees);
  c.pitchDegrees = std::clamp(float(camera.pitchDegrees), -kMaxPitch, kMaxPitch);
  c.fovYDegrees = float(camera.fovYDegrees);
  c.frameAll(box, aspect);
  if (!camera.autoFrame) c.distance = float(camera.distance);
  return c;
}

void OrbitCamera::frameAll(const Aabb& box, float aspect) {
  FramingOptions framing;
  framing.yawDegrees = yawDegrees;
  framing.pitchDegrees = pitchDegrees;
  framing.fovYDegrees = fovYDegrees;
  const Camera framed = frameBox(box, std::max(aspect, 1e-3f), framing);
  target = framed.target;
  distance = glm::length(framed.eye - framed.target);
}

void OrbitCamera::orbit(float dxPixels, float dyPixels) {
  yawDegrees = std::remainder(yawDegrees - kDegreesPerPixel * dxPixels, 360.0f);
  pitchDegrees = std::clamp(pitchDegrees + kDegreesPerPixel * dyPixels, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dxPixels, float dyPixels, float heightPixels) {
  const glm::vec3 forward = -direction(yawDegrees, pitchDegrees);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 up = glm::cross(right, forward);
  // mm per pixel at the target's depth.
  const float scale =
      2.0f * distance * std::tan(0.5f * glm::radians(fovYDegrees)) / std::max(heightPixels, 1.0f);
  target += scale * (-dxPixels * right + dyPixels * up);
}

void OrbitCamera::zoom(float steps) {
  distance = std::clamp(distance * std::pow(0.9f, steps), 1.0f, 1.0e5f);
}

glm::vec3 OrbitCamera::eye() const {
  return target + distance * direction(yawDegrees, pitchDegrees);
}

Camera OrbitCamera::toCamera(float radius) const {
  Camera c;
  c.target = target;
  c.eye = eye();
  c.up = glm::vec3(0.0f, 1.0f, 0.0f);
  c.fovYDegrees = fovYDegrees;
  c.nearPlane = std::max(distance - 1.5f * radius, 0.01f * distance);
  c.farPlane = distance + 1.5f * radius;
  return c;
}

}  // namespace mimic
