#version 330 core
// Capsule coverage: distance from the fragment to the segment, one pixel of soft rim.
in OverlayFragment {
  vec3 color;
  noperspective vec2 pixel;
  flat vec2 a;
  flat vec2 b;
  flat float radius;
} fin;

layout(location = 0) out vec4 outColor;

void main() {
  vec2 ab = fin.b - fin.a;
  float t = clamp(dot(fin.pixel - fin.a, ab) / max(dot(ab, ab), 1e-8), 0.0, 1.0);
  float dist = length(fin.pixel - (fin.a + t * ab));
  float coverage = clamp(fin.radius - dist + 0.5, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  outColor = vec4(fin.color, coverage);
}
