#version 330 core
// A filled disc with a dark outline about a fifth of its radius (at least one pixel) wide, so
// markers read on light and dark backgrounds alike.
in MarkerFragment {
  vec3 color;
  noperspective vec2 offset;
  flat float radius;
} fin;

layout(location = 0) out vec4 outColor;

void main() {
  float dist = length(fin.offset);
  float coverage = clamp(fin.radius - dist + 0.5, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  float outline = max(1.0, 0.2 * fin.radius);
  float inner = clamp(fin.radius - outline - dist + 0.5, 0.0, 1.0);
  outColor = vec4(mix(fin.color * 0.08, fin.color, inner), coverage);
}
