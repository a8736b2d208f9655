#version 330 core
// Overlay vertices (polyline segment ends and markers): pulled toward the eye by the overlay
// depth offset, so that overlays lying on the surface win the depth test against it.
#include "frame.glsl"

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aColor;  // linear
layout(location = 2) in float aSize;  // line width or marker radius, pixels

out OverlayVertex {
  vec3 color;
  float size;
} vout;

void main() {
  vout.color = aColor;
  vout.size = aSize;
  gl_Position = uProjection * pullTowardEye(uView * vec4(aPosition, 1.0));
}
