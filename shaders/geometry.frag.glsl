#version 330 core
// Geometry pass (single-sample, RGBA32F): xyz = unit surface normal in the requested space,
// w = linear depth (mm from the eye along the view direction). The clear value w = -1 marks
// the background.
in VertexData {
  vec3 worldPos;
  vec3 worldNormal;
  vec3 color;
  float viewDepth;
} fin;

uniform mat3 uNormalToOutput;  // identity (world space) or the view rotation (view space)

layout(location = 0) out vec4 outData;

void main() {
  vec3 n = normalize(fin.worldNormal);
  if (!gl_FrontFacing) n = -n;
  outData = vec4(normalize(uNormalToOutput * n), fin.viewDepth);
}
