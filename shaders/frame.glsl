// Per-frame values shared by every program (uniform block binding 0, std140; the C++ side is
// FrameBlock in src/render/scene_renderer.cpp).
layout(std140) uniform Frame {
  mat4 uView;
  mat4 uProjection;
  vec4 uEye;          // xyz: camera position, world space
  vec4 uViewport;     // width, height, 1/width, 1/height in pixels
  vec4 uOverlay;      // x: overlay depth offset toward the eye (mm)
};

// Clip-space position -> window pixel coordinates (origin bottom-left, GL convention).
vec2 clipToPixel(vec4 clip) { return (clip.xy / clip.w * 0.5 + 0.5) * uViewport.xy; }
vec2 pixelToNdc(vec2 pixel) { return pixel * uViewport.zw * 2.0 - 1.0; }

// Moves a view-space point toward the eye by uOverlay.x without moving it on screen.
vec4 pullTowardEye(vec4 viewPos) {
  float d = length(viewPos.xyz);
  float pulled = max(d - uOverlay.x, 0.01 * d);
  return vec4(viewPos.xyz * (pulled / max(d, 1e-6)), 1.0);
}
