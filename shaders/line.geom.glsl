#version 330 core
// A line segment -> a window-aligned quad around the capsule of its width, so joins between
// consecutive segments come out round. The segment is first clipped to the near plane, since
// points behind the eye have no window position.
#include "frame.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

in OverlayVertex {
  vec3 color;
  float size;
} gin[];

out OverlayFragment {
  vec3 color;
  noperspective vec2 pixel;
  flat vec2 a;
  flat vec2 b;
  flat float radius;
} gout;

void emit(vec2 pixel, float ndcDepth, vec3 color, vec2 a, vec2 b, float radius) {
  gout.color = color;
  gout.pixel = pixel;
  gout.a = a;
  gout.b = b;
  gout.radius = radius;
  gl_Position = vec4(pixelToNdc(pixel), ndcDepth, 1.0);
  EmitVertex();
}

void main() {
  vec4 c0 = gl_in[0].gl_Position;
  vec4 c1 = gl_in[1].gl_Position;
  // Signed distances to the near plane (z = -w in clip space).
  float d0 = c0.z + c0.w;
  float d1 = c1.z + c1.w;
  if (d0 < 0.0 && d1 < 0.0) return;
  if (d0 < 0.0) c0 = mix(c0, c1, d0 / (d0 - d1));
  if (d1 < 0.0) c1 = mix(c1, c0, d1 / (d1 - d0));
  c0.w = max(c0.w, 1e-6);
  c1.w = max(c1.w, 1e-6);

  vec2 a = clipToPixel(c0);
  vec2 b = clipToPixel(c1);
  float z0 = c0.z / c0.w;
  float z1 = c1.z / c1.w;
  float radius = 0.5 * gin[0].size;
  float extent = radius + 1.0;  // one pixel more for the anti-aliased rim
  vec2 along = b - a;
  float len = length(along);
  vec2 dir = len > 1e-4 ? along / len : vec2(1.0, 0.0);
  vec2 side = vec2(-dir.y, dir.x) * extent;
  vec3 color = gin[0].color;
  emit(a - dir * extent - side, z0, color, a, b, radius);
  emit(a - dir * extent + side, z0, color, a, b, radius);
  emit(b + dir * extent - side, z1, color, a, b, radius);
  emit(b + dir * extent + side, z1, color, a, b, radius);
  EndPrimitive();
}
