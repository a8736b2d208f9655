#pragma once
// The renderer's Camera and Lights for a scene file's camera and lights (anim/scene.h), so that
// every client (`mimic render`, the viewer, the benchmark) shows a shot the same way.
//
// Contract: `face` is the bounding box of the face the camera looks at (the rest mesh, so the
// view stays fixed while the face moves); the camera aims at its centre from the scene's yaw
// and pitch (frameBox's convention: yaw 0 in front, +90 on the subject's left, pitch + raises
// the eye) with the scene's vertical field of view. With autoFrame the whole box fits the
// image (frameBox, margin 1.1); otherwise the eye is `distance` mm from the box centre. Clip
// planes hug the box's bounding sphere either way. Lights keep the scene's direction (camera
// space, toward the light) and intensity for the key and fill, and the renderer's defaults for
// colours, the rim light and the ambient. Preconditions: the scene passed validateScene and
// aspect > 0.

#include "mimic/anim/scene.h"
#include "mimic/geometry/mesh.h"
#include "mimic/render/camera.h"
#include "mimic/render/render_scene.h"

namespace mimic {

Camera sceneCamera(const SceneCamera& camera, const Aabb& face, float aspect);
Lights sceneLights(const SceneLights& lights);

}  // namespace mimic
