#version 330 core
// The face mesh: world-space position, normal and colour for the skin shader (mesh.frag.glsl)
// and the geometry pass (geometry.frag.glsl).
#include "frame.glsl"

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aColor;  // linear; white without vertex colours

out VertexData {
  vec3 worldPos;
  vec3 worldNormal;
  vec3 color;
  float viewDepth;
} vout;

void main() {
  vec4 viewPos = uView * vec4(aPosition, 1.0);
  vout.worldPos = aPosition;
  vout.worldNormal = aNormal;
  vout.color = aColor;
  vout.viewDepth = -viewPos.z;
  gl_Position = uProjection * viewPos;
}
