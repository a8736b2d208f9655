#pragma once
// PNG files for rendered images (stb_image_write / stb_image).
//
// Contract: images are 8-bit RGBA, width x height, top row first, 4 bytes per pixel.
// writePng writes atomically (a temporary file beside the target, then a rename), so a reader
// never sees half a PNG; errors name the path. readPng converts any PNG stb can decode
// (grey, grey+alpha, RGB, palette) to RGBA; errors name the path and stb's reason.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};

Status writePng(const std::filesystem::path& path, int width, int height,
                const std::vector<uint8_t>& rgba);

Expected<RgbaImage> readPng(const std::filesystem::path& path);

}  // namespace mimic
