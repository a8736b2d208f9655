#version 330 core
// Skin shading, in linear light (the post pass encodes sRGB):
//  - diffuse: Lambert wrapped per colour channel, red furthest, so light bleeds past the
//    terminator with a warm tint as skin's subsurface scattering does (a cheap stand-in for
//    a diffusion profile); it also keeps shadowed furrow walls from going black;
//  - specular: GGX (Trowbridge-Reitz) with Smith-Schlick visibility and Schlick Fresnel;
//  - ambient: a sky/ground hemisphere blended by the normal's Y.
// Light "intensity" I is scaled so that a white Lambert surface facing a light shows I.
#include "frame.glsl"

in VertexData {
  vec3 worldPos;
  vec3 worldNormal;
  vec3 color;
  float viewDepth;
} fin;
#ifdef WIREFRAME
noperspective in vec3 gEdgeDistance;
uniform vec3 uWireColor;
uniform float uWireWidth;
#endif

uniform vec3 uAlbedo;
uniform float uSubsurface;
uniform float uRoughness;
uniform float uF0;
uniform vec3 uLightDir[3];       // world space, unit, toward the light
uniform vec3 uLightRadiance[3];  // colour * intensity, linear
uniform vec3 uSkyColor;          // linear, times the ambient intensity
uniform vec3 uGroundColor;

layout(location = 0) out vec4 outColor;

const float PI = 3.14159265358979;
// How far each channel wraps at subsurface = 1 (red scatters furthest in skin).
const vec3 kWrap = vec3(0.5, 0.3, 0.24);

vec3 wrappedDiffuse(float nDotL, vec3 wrap) {
  return max((vec3(nDotL) + wrap) / (1.0 + wrap), vec3(0.0));
}

float ggxSpecular(vec3 n, vec3 v, vec3 l, float roughness, float f0) {
  float nDotL = dot(n, l);
  float nDotV = max(dot(n, v), 1e-4);
  if (nDotL <= 0.0) return 0.0;
  vec3 h = normalize(v + l);
  float nDotH = max(dot(n, h), 0.0);
  float a = roughness * roughness;
  float a2 = a * a;
  float denom = nDotH * nDotH * (a2 - 1.0) + 1.0;
  float d = a2 / (PI * denom * denom);
  // Smith-Schlick with k = (r + 1)^2 / 8: Karis' remapping for analytic lights, which tames
  // the grazing-angle highlights of a rim light.
  float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
  float vis = 1.0 / ((nDotL * (1.0 - k) + k) * (nDotV * (1.0 - k) + k));
  float fresnel = f0 + (1.0 - f0) * pow(1.0 - max(dot(v, h), 0.0), 5.0);
  // D * G * F / (4 nl nv) * nl, times PI to match the diffuse term's scaling.
  return PI * d * vis * 0.25 * fresnel * nDotL;
}

void main() {
  vec3 n = normalize(fin.worldNormal);
  vec3 v = normalize(uEye.xyz - fin.worldPos);
  // Open meshes (a face mask) show their inside: shade it as a surface facing the viewer.
  if (!gl_FrontFacing) n = -n;
  vec3 albedo = uAlbedo * fin.color;
  vec3 wrap = uSubsurface * kWrap;

  vec3 color = albedo * mix(uGroundColor, uSkyColor, 0.5 + 0.5 * n.y);
  for (int i = 0; i < 3; ++i) {
    float nDotL = dot(n, uLightDir[i]);
    color += uLightRadiance[i] * (albedo * wrappedDiffuse(nDotL, wrap) +
                                  ggxSpecular(n, v, uLightDir[i], uRoughness, uF0));
  }
#ifdef WIREFRAME
  float edge = min(gEdgeDistance.x, min(gEdgeDistance.y, gEdgeDistance.z));
  float coverage = 1.0 - smoothstep(0.5 * uWireWidth - 0.5, 0.5 * uWireWidth + 0.5, edge);
  color = mix(color, uWireColor, coverage);
#endif
  outColor = vec4(color, 1.0);
}
