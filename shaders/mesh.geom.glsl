#version 330 core
// Wireframe variant of the mesh pass: passes triangles through and adds each corner's
// window-space distance to the opposite edge, so the fragment shader can draw anti-aliased
// edges of constant pixel width (Baerentzen et al., "Single-pass wireframe rendering", 2006).
#include "frame.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in VertexData {
  vec3 worldPos;
  vec3 worldNormal;
  vec3 color;
  float viewDepth;
} gin[];

out VertexData {
  vec3 worldPos;
  vec3 worldNormal;
  vec3 color;
  float viewDepth;
} gout;
noperspective out vec3 gEdgeDistance;

void main() {
  vec2 p0 = clipToPixel(gl_in[0].gl_Position);
  vec2 p1 = clipToPixel(gl_in[1].gl_Position);
  vec2 p2 = clipToPixel(gl_in[2].gl_Position);
  // Twice the triangle's area over an edge's length is the opposite corner's height.
  float area2 = abs((p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y));
  vec3 heights = vec3(area2 / max(length(p2 - p1), 1e-6), area2 / max(length(p2 - p0), 1e-6),
                      area2 / max(length(p1 - p0), 1e-6));
  // Corners behind the eye have no window position; give up on edges for that triangle.
  bool behind = gl_in[0].gl_Position.w <= 0.0 || gl_in[1].gl_Position.w <= 0.0 ||
                gl_in[2].gl_Position.w <= 0.0;
  for (int i = 0; i < 3; ++i) {
    gout.worldPos = gin[i].worldPos;
    gout.worldNormal = gin[i].worldNormal;
    gout.color = gin[i].color;
    gout.viewDepth = gin[i].viewDepth;
    vec3 d = vec3(0.0);
    d[i] = heights[i];
    gEdgeDistance = behind ? vec3(1e6) : d;
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
  }
  EndPrimitive();
}
