// Tests of sceneCamera / sceneLights (render/scene_view.h): a scene file's camera and lights
// as the renderer's, checked against frameBox and against the geometry of yaw, pitch and
// distance computed here.

#include <cmath>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "mimic/render/scene_view.h"

namespace mimic {
namespace {

const Aabb kFace{{-80.0f, -110.0f, -40.0f}, {80.0f, 120.0f, 95.0f}};

TEST(SceneView, AutoFrameIsFrameBoxFromTheScenesDirection) {
  SceneCamera c;
  c.yawDegrees = 30.0;
  c.pitchDegrees = 10.0;
  c.fovYDegrees = 25.0;
  const Camera cam = sceneCamera(c, kFace, 16.0f / 9.0f);
  FramingOptions f;
  f.yawDegrees = 30.0f;
  f.pitchDegrees = 10.0f;
  f.fovYDegrees = 25.0f;
  const Camera expected = frameBox(kFace, 16.0f / 9.0f, f);
  EXPECT_EQ(cam.eye, expected.eye);
  EXPECT_EQ(cam.target, expected.target);
  EXPECT_EQ(cam.fovYDegrees, 25.0f);
  EXPECT_EQ(cam.nearPlane, expected.nearPlane);
  EXPECT_EQ(cam.farPlane, expected.farPlane);
  // Every corner of the face is in the picture.
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 corner((k & 1) ? kFace.max.x : kFace.min.x, (k & 2) ? kFace.max.y : kFace.min.y,
                           (k & 4) ? kFace.max.z : kFace.min.z);
    ASSERT_TRUE(projectToPixel(cam, 1600, 900, corner).has_value()) << k;
  }
}

TEST(SceneView, FixedDistancePlacesTheEyeOnTheYawPitchRay) {
  SceneCamera c;
  c.autoFrame = false;
  c.distance = 900.0;
  c.yawDegrees = 90.0;  // the subject's left, +X
  c.pitchDegrees = 20.0;
  const Camera cam = sceneCamera(c, kFace, 1.0f);
  std::string why;
  ASSERT_TRUE(cam.validate(&why)) << why;
  const glm::vec3 centre = kFace.center();
  EXPECT_EQ(cam.target, centre);
  EXPECT_NEAR(glm::length(cam.eye - centre), 900.0f, 1e-3f);
  const float pitch = glm::radians(20.0f);
  const glm::vec3 dir = glm::normalize(cam.eye - centre);
  EXPECT_NEAR(dir.x, std::cos(pitch), 1e-5f);
  EXPECT_NEAR(dir.y, std::sin(pitch), 1e-5f);
  EXPECT_NEAR(dir.z, 0.0f, 1e-5f);
  // The clip planes still hold the whole face.
  const float radius = 0.5f * glm::length(kFace.size());
  EXPECT_LE(cam.nearPlane, 900.0f - radius);
  EXPECT_GE(cam.farPlane, 900.0f + radius);
  EXPECT_GT(cam.nearPlane, 0.0f);
}

TEST(SceneView, EyeInsideTheFacesSphereKeepsAPositiveNearPlane) {
  SceneCamera c;
  c.autoFrame = false;
  c.distance = 50.0;
  const Camera cam = sceneCamera(c, kFace, 1.0f);
  std::string why;
  EXPECT_TRUE(cam.validate(&why)) << why;
  EXPECT_NEAR(cam.nearPlane, 0.5f, 1e-6f);
}

TEST(SceneView, LightsKeepTheScenesKeyAndFill) {
  SceneLights l;
  l.key = {{-1.0, 2.0, 0.5}, 2.5};
  l.fill = {{0.3, 0.0, 1.0}, 0.0};
  const Lights out = sceneLights(l);
  EXPECT_EQ(out.key.direction, glm::vec3(-1.0f, 2.0f, 0.5f));
  EXPECT_EQ(out.key.intensity, 2.5f);
  EXPECT_EQ(out.fill.direction, glm::vec3(0.3f, 0.0f, 1.0f));
  EXPECT_EQ(out.fill.intensity, 0.0f);
  EXPECT_TRUE(out.cameraRelative);
  // The rest is the renderer's rig, and the defaults agree with it.
  const Lights rig;
  EXPECT_EQ(out.rim.intensity, rig.rim.intensity);
  EXPECT_EQ(out.ambientIntensity, rig.ambientIntensity);
  const Lights defaults = sceneLights(SceneLights{});
  EXPECT_EQ(defaults.key.direction, rig.key.direction);
  EXPECT_EQ(defaults.key.intensity, rig.key.intensity);
  EXPECT_EQ(defaults.fill.direction, rig.fill.direction);
  EXPECT_EQ(defaults.fill.intensity, rig.fill.intensity);
}

}  // namespace
}  // namespace mimic
