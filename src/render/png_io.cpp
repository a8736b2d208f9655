#include "mimic/render/png_io.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstring>
#include <limits>
#include <string>

#include "mimic/util/atomic_file.h"

namespace mimic {

namespace {

void appendToString(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
}

}  // namespace

Status writePng(const std::filesystem::path& path, int width, int height,
                const std::vector<uint8_t>& rgba) {
  if (width < 1 || height < 1 || width > (1 << 16) || height > (1 << 16))
    return Error{path.string() + ": cannot write a " + std::to_string(width) + "x" +
                 std::to_string(height) + " PNG"};
  if (rgba.size() != size_t(width) * size_t(height) * 4)
    return Error{path.string() + ": pixel buffer holds " + std::to_string(rgba.size()) +
                 " bytes, a " + std::to_string(width) + "x" + std::to_string(height) +
                 " RGBA image needs " + std::to_string(size_t(width) * height * 4)};
  std::string bytes;
  if (!stbi_write_png_to_func(appendToString, &bytes, width, height, 4, rgba.data(), width * 4))
    return Error{path.string() + ": PNG encoding failed"};
  return writeFileAtomically(path, bytes);
}

Expected<RgbaImage> readPng(const std::filesystem::path& path) {
  Expected<std::string> bytes = readFile(path);
  if (!bytes) return bytes.error();
  if (bytes->size() > size_t(std::numeric_limits<int>::max()))
    return Error{path.string() + ": file too large"};
  int width = 0, height = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes->data()),
                                          int(bytes->size()), &width, &height, &channels, 4);
  if (!pixels)
    return Error{path.string() + ": not a readable image (" + stbi_failure_reason() + ")"};
  RgbaImage image;
  image.width = width;
  image.height = height;
  image.rgba.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
  stbi_image_free(pixels);
  return image;
}

}  // namespace mimic
