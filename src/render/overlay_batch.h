#pragma once
// Private to mimic_render: a scene's polylines and markers packed into one vertex array, in
// four ranges: depth-tested lines, on-top lines, depth-tested markers, on-top markers. Lines
// become GL_LINES pairs (one per segment), markers GL_POINTS; colours are linear.

#include <vector>

#include <glm/vec3.hpp>

#include "mimic/render/render_scene.h"

namespace mimic::gl {

struct OverlayVertex {
  glm::vec3 position;
  glm::vec3 color;  // linear
  float size;       // line width or marker radius, pixels
};

struct OverlayRange {
  int first = 0;
  int count = 0;
};

struct OverlayBatch {
  std::vector<OverlayVertex> vertices;
  OverlayRange lines[2];  // [0] depth-tested, [1] always on top
  OverlayRange markers[2];
};

OverlayBatch buildOverlayBatch(const RenderScene& scene);

}  // namespace mimic::gl
