#version 330 core
// Resolved linear HDR colour -> display: exposure, clamp, sRGB encoding (IEC 61966-2-1).
uniform sampler2D uHdr;
uniform float uExposure;
uniform ivec2 uOrigin;  // the target viewport's lower-left corner, pixels

layout(location = 0) out vec4 outColor;

vec3 linearToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

void main() {
  vec3 linear = texelFetch(uHdr, ivec2(gl_FragCoord.xy) - uOrigin, 0).rgb * uExposure;
  outColor = vec4(linearToSrgb(linear), 1.0);
}
