#pragma once
// OpenEXR frames for compositing: the beauty in linear light, depth and normals of one
// RenderResult in a single-part scanline file (OpenEXR 3, ZIP compression, lossless).
//
// Channels (as `exrheader` lists them):
//  - R, G, B, A: HALF, the renderer's linearRgba (linear light, Rec. 709 / sRGB primaries,
//    before exposure). The background is part of the picture, so A is 1 everywhere (an opaque,
//    premultiplied image); a matte of the face is where Z is finite.
//  - Z: FLOAT, linear depth in mm along the view direction (the camera-space z of the
//    worldToCamera attribute below, not the z-buffer value); +infinity where no mesh is, as
//    the renderer reads it back.
//  - N.X, N.Y, N.Z: FLOAT, unit surface normals in world space (Mimic's frame: +Y up, the face
//    looks toward +Z, the subject's left is +X) or view space, whichever the renderer produced
//    (RenderOptions::normalSpace; the header's "normalSpace" string says which); (0, 0, 0)
//    where no mesh is.
// Z and N are written only when the result holds them; linearRgba is required.
//
// Header attributes: the standard worldToCamera and worldToNDC matrices (OpenEXR's and
// RenderMan's conventions: camera space left-handed, +z the viewing direction; NDC (0, 0) the
// top-left and (1, 1) the bottom-right corner of the image) when a camera is given,
// framesPerSecond when fps is given, and the strings "normalSpace" ("world" or "view"),
// "depthUnit" ("mm"), "software" and "comments". No date, so the same image gives the same
// bytes.
//
// Writes atomically (writeFileAtomicallyWith); errors name the path and OpenEXR's reason.

#include <filesystem>
#include <optional>
#include <string>

#include "mimic/render/camera.h"
#include "mimic/render/offscreen_renderer.h"
#include "mimic/render/scene_renderer.h"
#include "mimic/util/expected.h"

namespace mimic {

struct ExrWriteOptions {
  std::optional<Camera> camera;                  // adds worldToCamera and worldToNDC
  std::optional<double> framesPerSecond;         // adds framesPerSecond (as a rational)
  NormalSpace normalSpace = NormalSpace::World;  // what the result's normals are in
  std::string comments;                          // free text, e.g. the scene and frame
};

Status writeExr(const std::filesystem::path& path, const RenderResult& image,
                const ExrWriteOptions& options = {});

}  // namespace mimic
