#pragma once
// Camera: a perspective look-at camera, the helper that frames a bounding box from a direction,
// and the projection of world points to image pixels.
//
// Contract: positions in millimetres (Mimic's world frame: right-handed, +Y up, the face looks
// toward +Z). `fovYDegrees` is the full vertical field of view. The image aspect is width /
// height. Pixel coordinates have their origin at the top-left corner of the image (row 0 is the
// first row of a PNG), x to the right, y down; the centre of pixel (i, j) is (i + 0.5, j + 0.5).
// The matrices follow OpenGL's conventions (view space looks down -Z, clip depth in [-w, w]).

#include <optional>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"

namespace mimic {

struct Camera {
  glm::vec3 eye{0.0f, 0.0f, 500.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovYDegrees = 30.0f;
  float nearPlane = 1.0f;  // distances along the view direction, 0 < near < far
  float farPlane = 10000.0f;

  // False (with a reason) for a degenerate camera: eye == target, up parallel to the view
  // direction, fov outside (0, 180), bad clip planes, non-finite values.
  bool validate(std::string* error) const;

  glm::mat4 viewMatrix() const;
  glm::mat4 projectionMatrix(float aspect) const;
  glm::vec3 forward() const;  // unit vector from eye toward target
};

struct FramingOptions {
  // Direction the camera looks from, as seen from the box centre: yaw turns around +Y
  // (0 = in front, on +Z; +90 = on the subject's left, +X), pitch raises the eye (+90 = above).
  float yawDegrees = 0.0f;
  float pitchDegrees = 0.0f;
  float fovYDegrees = 30.0f;
  float margin = 1.1f;  // >= 1: the box's bounding sphere fills 1/margin of the smaller extent
  bool validate(std::string* error) const;
};

// A camera that sees the whole box (its bounding sphere) from the given direction, with clip
// planes hugging the sphere. Up is +Y, or -Z/+Z when looking straight down/up.
Camera frameBox(const Aabb& box, float aspect, const FramingOptions& options = {});

// Where `world` lands on a width x height image: pixel coordinates (see above) and, in z, the
// distance from the eye along the view direction (the linear depth the renderer reads back).
// Empty for points behind the eye or outside the clip planes.
std::optional<glm::vec3> projectToPixel(const Camera& camera, int width, int height,
                                        const glm::vec3& world);

}  // namespace mimic
