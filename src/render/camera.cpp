#include "mimic/render/camera.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace mimic {

namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool fail(std::string* error, const char* message) {
  if (error) *error = message;
  return false;
}

}  // namespace

bool Camera::validate(std::string* error) const {
  if (!finite(eye) || !finite(target) || !finite(up))
    return fail(error, "camera: eye, target and up must be finite");
  const glm::vec3 view = target - eye;
  if (glm::length(view) <= 0.0f) return fail(error, "camera: eye and target coincide");
  if (glm::length(glm::cross(glm::normalize(view), up)) < 1e-6f)
    return fail(error, "camera: up is zero or parallel to the view direction");
  if (!(fovYDegrees > 0.0f && fovYDegrees < 180.0f))
    return fail(error, "camera: fovYDegrees must be in (0, 180)");
  if (!(nearPlane > 0.0f && farPlane > nearPlane && std::isfinite(farPlane)))
    return fail(error, "camera: clip planes must satisfy 0 < near < far < inf");
  return true;
}

glm::mat4 Camera::viewMatrix() const {
  return glm::lookAt(eye, target, up);
}

glm::mat4 Camera::projectionMatrix(float aspect) const {
  return glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
}

glm::vec3 Camera::forward() const {
  return glm::normalize(target - eye);
}

bool FramingOptions::validate(std::string* error) const {
  if (!std::isfinite(yawDegrees) || !std::isfinite(pitchDegrees))
    return fail(error, "framing: yaw and pitch must be finite");
  if (!(pitchDegrees >= -90.0f && pitchDegrees <= 90.0f))
    return fail(error, "framing: pitch must be in [-90, 90] degrees");
  if (!(fovYDegrees > 0.0f && fovYDegrees < 180.0f))
    return fail(error, "framing: fovYDegrees must be in (0, 180)");
  if (!(margin >= 1.0f && std::isfinite(margin)))
    return fail(error, "framing: margin must be >= 1");
  return true;
}

Camera frameBox(const Aabb& box, float aspect, const FramingOptions& options) {
  assert(options.validate(nullptr) && aspect > 0.0f);
  const float yaw = glm::radians(options.yawDegrees);
  const float pitch = glm::radians(options.pitchDegrees);
  const glm::vec3 fromCenter{std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                             std::cos(yaw) * std::cos(pitch)};
  // A zero box (a single point) still gets a usable camera.
  const float radius = std::max(0.5f * glm::length(box.size()), 1e-3f);
  const float halfFovY = 0.5f * glm::radians(options.fovYDegrees);
  const float halfFovX = std::atan(std::tan(halfFovY) * aspect);
  const float distance = options.margin * radius / std::sin(std::min(halfFovY, halfFovX));

  Camera camera;
  camera.target = box.center();
  camera.eye = camera.target + distance * fromCenter;
  // Near the poles +Y is parallel to the view direction; use the front direction instead.
  camera.up = std::abs(fromCenter.y) > 0.999f
                  ? glm::vec3(0.0f, 0.0f, -std::copysign(1.0f, fromCenter.y))
                  : glm::vec3(0.0f, 1.0f, 0.0f);
  camera.fovYDegrees = options.fovYDegrees;
  camera.nearPlane = std::max(distance - 1.5f * radius, 0.01f * distance);
  camera.farPlane = distance + 1.5f * radius;
  return camera;
}

std::optional<glm::vec3> projectToPixel(const Camera& camera, int width, int height,
                                        const glm::vec3& world) {
  const glm::vec4 view = camera.viewMatrix() * glm::vec4(world, 1.0f);
  const float depth = -view.z;
  if (depth < camera.nearPlane || depth > camera.farPlane) return std::nullopt;
  const glm::vec4 clip = camera.projectionMatrix(float(width) / float(height)) * view;
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return glm::vec3((ndc.x * 0.5f + 0.5f) * float(width), (0.5f - ndc.y * 0.5f) * float(height),
                   depth);
}

}  // namespace mimic
