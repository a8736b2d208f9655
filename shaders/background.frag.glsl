#version 330 core
// Neutral grey backdrop: a vertical gradient with a faint vignette, in linear light.
in vec2 vUv;

uniform vec3 uTop;     // linear
uniform vec3 uBottom;  // linear

layout(location = 0) out vec4 outColor;

void main() {
  vec3 color = mix(uBottom, uTop, smoothstep(0.0, 1.0, vUv.y));
  vec2 fromCenter = vUv - 0.5;
  color *= 1.0 - 0.25 * dot(fromCenter, fromCenter);
  outColor = vec4(color, 1.0);
}
