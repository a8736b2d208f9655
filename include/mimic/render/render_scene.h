#pragma once
// RenderScene: everything one frame shows, as plain data the renderer reads and never keeps.
//
// Contract: colours are display (sRGB-encoded) values in [0, 1], as a colour picker gives them;
// the renderer converts them to linear light. Light intensities are linear multipliers.
// Directions point toward the light and need not be unit length. Overlay widths and radii are
// in output pixels. The mesh is borrowed for the duration of a render call; it must satisfy
// TriMesh's contract (checkMesh), and `vertexColors` is empty or one entry per vertex.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/render/camera.h"

namespace mimic {

class MouthCavity;  // mask/mouth_cavity.h

// A 3D polyline drawn as a screen-space ribbon of constant pixel width with round joins.
struct Polyline {
  std::vector<glm::vec3> points;  // world positions, mm; fewer than two draw nothing
  glm::vec3 color{1.0f, 0.2f, 0.1f};
  float widthPixels = 2.0f;
  bool closed = false;       // joins the last point to the first
  bool alwaysOnTop = false;  // drawn over everything, never occluded
};

// A characteristic point drawn as a screen-space disc with a thin dark outline.
struct Marker {
  glm::vec3 position{0.0f};
  glm::vec3 color{1.0f, 0.85f, 0.1f};
  float radiusPixels = 4.0f;
  bool alwaysOnTop = false;
};

struct DirectionalLight {
  glm::vec3 direction{0.0f, 0.0f, 1.0f};  // toward the light
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
};

// A studio rig: key, fill and rim directional lights plus a hemisphere ambient (sky above,
// ground below, blended by the normal's Y).
struct Lights {
  DirectionalLight key{{-0.45f, 0.7f, 0.55f}, {1.0f, 0.97f, 0.92f}, 1.6f};
  DirectionalLight fill{{0.75f, 0.05f, 0.65f}, {0.85f, 0.9f, 1.0f}, 0.3f};
  DirectionalLight rim{{0.35f, 0.45f, -0.85f}, {1.0f, 1.0f, 1.0f}, 0.45f};
  // True: directions are in camera space (x right, y up, +z toward the viewer), so the rig
  // turns with the camera and every view is lit the same way. False: world space.
  bool cameraRelative = true;
  glm::vec3 skyColor{0.62f, 0.66f, 0.72f};
  glm::vec3 groundColor{0.36f, 0.32f, 0.30f};
  float ambientIntensity = 0.2f;
};

// Skin: wrapped (per channel, red wraps furthest, which stands in for subsurface scattering)
// Lambert diffuse plus a GGX specular lobe.
struct SkinMaterial {
  glm::vec3 albedo{0.80f, 0.62f, 0.54f};
  float subsurface = 0.6f;  // 0 = plain Lambert; 1 = wide, red terminator
  float roughness = 0.5f;   // GGX perceptual roughness in (0, 1]
  float specular = 0.5f;    // scales skin's F0 of about 0.028 (0 = none, 1 = 2x)
};

// What lies behind an opening of the skin (the mouth's interior): a surface on the mesh's
// vertices and vertices of its own (numbered after the mesh's: index mesh vertexCount() + i is
// positions[i]), drawn with its own material and its own normals (area-weighted over its own
// triangles, so the lips' edge is shaded as the interior's rim). `shade` multiplies the
// albedo per own vertex (a linear factor: darker toward the back of a cavity, which no light
// reaches; the mesh's vertices have 1), and vertex colours are not used. The default is the
// dark, matte red of a mouth cavity in shadow (MouthCavity, mask/mouth_cavity.h, makes one).
struct InteriorSurface {
  std::vector<std::array<uint32_t, 3>> triangles;  // into the mesh's vertices, then its own
  std::vector<glm::vec3> positions;                // its own vertices, mm
  std::vector<float> shade;                        // empty (1) or one per own vertex, [0, 1]
  SkinMaterial material{{0.20f, 0.06f, 0.06f}, 0.0f, 0.9f, 0.0f};
};

// The mouth's cavity (mask/mouth_cavity.h) as the interior behind the lips, placed for the
// skin at `skin` (the mesh's positions): its triangles, its own vertices and its shade.
void setMouthInterior(const MouthCavity& cavity, std::span<const glm::vec3> skin,
                      InteriorSurface* out);

struct RenderScene {
  const TriMesh* mesh = nullptr;  // may be null: only the background and overlays are drawn
  SkinMaterial material;
  // Optional, borrowed like the mesh: each drawn after it with its own material (no vertex
  // colours), in order: the mouth's interior, or the other parts of a mesh file.
  std::span<const InteriorSurface> interiors;
  // Optional per-vertex colour multiplied into the albedo (a mask or heat map); sRGB.
  std::vector<glm::vec3> vertexColors;
  std::vector<Polyline> lines;
  std::vector<Marker> markers;
  Camera camera;
  Lights lights;
  bool wireframe = false;  // draws the triangle edges over the shaded surface
  glm::vec3 wireColor{0.12f, 0.12f, 0.14f};
  float wireWidthPixels = 1.0f;
  // Overlays are pulled this far toward the eye (mm) so that lines lying on a tessellated
  // surface stay visible while lines behind it stay hidden. Unset: 1% of the mesh's bounding
  // box diagonal (or of the camera distance without a mesh).
  std::optional<float> overlayDepthOffset;
  glm::vec3 backgroundTop{0.58f, 0.58f, 0.58f};
  glm::vec3 backgroundBottom{0.30f, 0.30f, 0.30f};
  float exposure = 1.0f;

  // Checks the numbers a user can get wrong (mesh attribute sizes, non-finite overlay points,
  // negative widths, the camera); the error names the element.
  Status validate() const;
};

// The i-th colour of a fixed, deterministic palette of well-separated hues (cycles after 12),
// for colouring named overlays.
glm::vec3 paletteColor(size_t index);

// sRGB transfer functions, per channel.
glm::vec3 srgbToLinear(const glm::vec3& srgb);
glm::vec3 linearToSrgb(const glm::vec3& linear);

}  // namespace mimic
