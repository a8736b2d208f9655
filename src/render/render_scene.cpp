#include "mimic/render/render_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "mimic/mask/mouth_cavity.h"

namespace mimic {

namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

float toLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float toSrgb(float c) {
  c = std::fmin(std::fmax(c, 0.0f), 1.0f);
  return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

Status checkLights(const Lights& lights) {
  for (const DirectionalLight* l : {&lights.key, &lights.fill, &lights.rim}) {
    if (!finite(l->direction) || !finite(l->color) || !std::isfinite(l->intensity))
      return Error{"lights: non-finite direction, colour or intensity"};
    if (l->intensity != 0.0f && l->direction == glm::vec3(0.0f))
      return Error{"lights: a light with intensity has a zero direction"};
  }
  if (!std::isfinite(lights.ambientIntensity)) return Error{"lights: non-finite ambient"};
  return {};
}

Status checkOverlays(const RenderScene& scene) {
  for (size_t i = 0; i < scene.lines.size(); ++i) {
    const Polyline& line = scene.lines[i];
    if (!(line.widthPixels > 0.0f && line.widthPixels < 1000.0f))
      return Error{"line " + std::to_string(i) + ": width must be in (0, 1000) pixels"};
    for (size_t k = 0; k < line.points.size(); ++k)
      if (!finite(line.points[k]))
        return Error{"line " + std::to_string(i) + ": point " + std::to_string(k) +
                     " is not finite"};
  }
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const Marker& m = scene.markers[i];
    if (!finite(m.position))
      return Error{"marker " + std::to_string(i) + ": position is not finite"};
    if (!(m.radiusPixels > 0.0f && m.radiusPixels < 1000.0f))
      return Error{"marker " + std::to_string(i) + ": radius must be in (0, 1000) pixels"};
  }
  return {};
}

// One interior against the mesh it is drawn with; errors name it ("interior", or "interior k"
// when it is not the first).
Status checkInterior(const InteriorSurface& in, size_t k, const TriMesh& mesh) {
  const std::string name = k == 0 ? "interior" : "interior " + std::to_string(k);
  const size_t count = mesh.positions.size() + in.positions.size();
  for (size_t t = 0; t < in.triangles.size(); ++t)
    for (uint32_t v : in.triangles[t])
      if (v >= count)
        return Error{name + ": triangle " + std::to_string(t) + " uses vertex " +
                     std::to_string(v) + " of " + std::to_string(count) + " (the mesh's " +
                     std::to_string(mesh.positions.size()) + " and its own " +
                     std::to_string(in.positions.size()) + ")"};
  for (size_t i = 0; i < in.positions.size(); ++i)
    if (!finite(in.positions[i]))
      return Error{name + ": position " + std::to_string(i) + " is not finite"};
  if (!in.shade.empty() && in.shade.size() != in.positions.size())
    return Error{name + ": shade must be empty or one per own vertex (" +
                 std::to_string(in.positions.size()) + "), got " + std::to_string(in.shade.size())};
  for (size_t i = 0; i < in.shade.size(); ++i)
    if (!(in.shade[i] >= 0.0f && in.shade[i] <= 1.0f))
      return Error{name + ": shade " + std::to_string(i) + " must be in [0, 1]"};
  if (!(in.material.roughness > 0.0f && in.material.roughness <= 1.0f))
    return Error{name + " material: roughness must be in (0, 1]"};
  return {};
}

}  // namespace

void setMouthInterior(const MouthCavity& cavity, std::span<const glm::vec3> skin,
                      InteriorSurface* out) {
  out->triangles = cavity.triangles();
  cavity.place(skin, &out->positions);
  out->shade = cavity.shade();
}

Status RenderScene::validate() const {
  std::string why;
  if (!camera.validate(&why)) return Error{why};
  if (mesh) {
    if (!mesh->normals.empty() && mesh->normals.size() != mesh->positions.size())
      return Error{"mesh: normals must be empty or one per vertex"};
    if (!vertexColors.empty() && vertexColors.size() != mesh->positions.size())
      return Error{"vertexColors: must be empty or one per vertex (" +
                   std::to_string(mesh->positions.size()) + "), got " +
                   std::to_string(vertexColors.size())};
    for (size_t t = 0; t < mesh->triangles.size(); ++t)
      for (uint32_t v : mesh->triangles[t])
        if (v >= mesh->positions.size())
          return Error{"mesh: triangle " + std::to_string(t) + " uses vertex " + std::to_string(v) +
                       " of " + std::to_string(mesh->positions.size())};
    for (size_t k = 0; k < interiors.size(); ++k)
      if (Status st = checkInterior(interiors[k], k, *mesh); !st) return st;
  } else if (!vertexColors.empty()) {
    return Error{"vertexColors given without a mesh"};
  } else if (std::any_of(interiors.begin(), interiors.end(),
                         [](const InteriorSurface& in) { return !in.triangles.empty(); })) {
    return Error{"interior given without a mesh"};
  }
  if (Status st = checkLights(lights); !st) return st;
  if (!(material.roughness > 0.0f && material.roughness <= 1.0f))
    return Error{"material: roughness must be in (0, 1]"};
  if (!(wireWidthPixels > 0.0f)) return Error{"wireWidthPixels must be positive"};
  if (overlayDepthOffset && !std::isfinite(*overlayDepthOffset))
    return Error{"overlayDepthOffset must be finite"};
  if (!(exposure >= 0.0f && std::isfinite(exposure))) return Error{"exposure must be >= 0"};
  return checkOverlays(*this);
}

glm::vec3 paletteColor(size_t index) {
  // Hand-picked for contrast against skin and a grey background (after Kelly's colours).
  static constexpr std::array<glm::vec3, 12> kPalette{{{0.90f, 0.10f, 0.10f},
                                                       {0.10f, 0.45f, 0.95f},
                                                       {0.10f, 0.75f, 0.25f},
                                                       {1.00f, 0.75f, 0.00f},
                                                       {0.65f, 0.20f, 0.85f},
                                                       {0.00f, 0.80f, 0.80f},
                                                       {1.00f, 0.45f, 0.00f},
                                                       {0.95f, 0.30f, 0.65f},
                                                       {0.55f, 0.80f, 0.10f},
                                                       {0.20f, 0.20f, 0.55f},
                                                       {0.55f, 0.30f, 0.10f},
                                                       {0.95f, 0.95f, 0.95f}}};
  return kPalette[index % kPalette.size()];
}

glm::vec3 srgbToLinear(const glm::vec3& c) {
  return {toLinear(c.x), toLinear(c.y), toLinear(c.z)};
}

glm::vec3 linearToSrgb(const glm::vec3& c) {
  return {toSrgb(c.x), toSrgb(c.y), toSrgb(c.z)};
}

}  // namespace mimic
