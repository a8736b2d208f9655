#version 330 core
// A marker point -> a window-aligned square around its disc.
#include "frame.glsl"

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;

in OverlayVertex {
  vec3 color;
  float size;
} gin[];

out MarkerFragment {
  vec3 color;
  noperspective vec2 offset;  // pixels from the disc's centre
  flat float radius;
} gout;

void main() {
  vec4 c = gl_in[0].gl_Position;
  if (c.z + c.w < 0.0 || c.w <= 0.0) return;  // behind the near plane
  vec2 center = clipToPixel(c);
  float z = c.z / c.w;
  float radius = gin[0].size;
  float extent = radius + 1.0;
  for (int i = 0; i < 4; ++i) {
    vec2 offset = vec2((i & 1) == 0 ? -extent : extent, (i & 2) == 0 ? -extent : extent);
    gout.color = gin[0].color;
    gout.offset = offset;
    gout.radius = radius;
    gl_Position = vec4(pixelToNdc(center + offset), z, 1.0);
    EmitVertex();
  }
  EndPrimitive();
}
