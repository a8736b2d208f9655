#include "mimic/render/exr_io.h"

#include <exception>
#include <vector>

#include <Imath/ImathMatrix.h>
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <glm/mat4x4.hpp>

#include "mimic/util/atomic_file.h"

namespace mimic {

namespace {

// GLM is column-major with column vectors (p' = M p); Imath is row-major with row vectors
// (p' = p M). The two layouts coincide element for element: X[i][j] = m[i][j].
Imath::M44f toImath(const glm::mat4& m) {
  Imath::M44f x;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) x[i][j] = m[i][j];
  return x;
}

// OpenEXR's (RenderMan's) camera space: left-handed, +z along the view. OpenGL's view space
// looks down -z, so the z axis flips.
glm::mat4 worldToCamera(const Camera& camera) {
  glm::mat4 flipZ(1.0f);
  flipZ[2][2] = -1.0f;
  return flipZ * camera.viewMatrix();
}

// OpenEXR's NDC: (0, 0) top-left, (1, 1) bottom-right of the image, after the divide by w.
glm::mat4 worldToNdc(const Camera& camera, float aspect) {
  glm::mat4 toNdc(1.0f);  // x' = (x + w) / 2, y' = (w - y) / 2
  toNdc[0][0] = 0.5f;
  toNdc[1][1] = -0.5f;
  toNdc[3][0] = 0.5f;
  toNdc[3][1] = 0.5f;
  return toNdc * camera.projectionMatrix(aspect) * camera.viewMatrix();
}

Imf::Header makeHeader(const RenderResult& image, const ExrWriteOptions& options) {
  Imf::Header header(image.width, image.height, 1.0f, Imath::V2f(0.0f, 0.0f), 1.0f,
                     Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);
  Imf::ChannelList& channels = header.channels();
  for (const char* c : {"R", "G", "B", "A"}) channels.insert(c, Imf::Channel(Imf::HALF));
  if (!image.depth.empty()) channels.insert("Z", Imf::Channel(Imf::FLOAT));
  if (!image.normals.empty())
    for (const char* c : {"N.X", "N.Y", "N.Z"}) channels.insert(c, Imf::Channel(Imf::FLOAT));
  if (options.camera) {
    const float aspect = float(image.width) / float(image.height);
    Imf::addWorldToCamera(header, toImath(worldToCamera(*options.camera)));
    Imf::addWorldToNDC(header, toImath(worldToNdc(*options.camera, aspect)));
  }
  if (options.framesPerSecond)
    Imf::addFramesPerSecond(header, Imf::Rational(*options.framesPerSecond));
  header.insert("normalSpace",
                Imf::StringAttribute(options.normalSpace == NormalSpace::World ? "world" : "view"));
  header.insert("depthUnit", Imf::StringAttribute("mm"));
  header.insert("software", Imf::StringAttribute("Mimic"));
  if (!options.comments.empty()) Imf::addComments(header, options.comments);
  return header;
}

Status checkSizes(const std::filesystem::path& path, const RenderResult& image) {
  const size_t pixels = size_t(image.width) * size_t(image.height);
  const std::string where = path.string() + ": ";
  if (image.width <= 0 || image.height <= 0) return Error{where + "the image is empty"};
  if (image.linearRgba.size() != 4 * pixels)
    return Error{where + "the render result has no linear colour (RenderOutputs::linearColor)"};
  if (!image.depth.empty() && image.depth.size() != pixels)
    return Error{where + "the depth image has " + std::to_string(image.depth.size()) +
                 " pixels, not " + std::to_string(pixels)};
  if (!image.normals.empty() && image.normals.size() != pixels)
    return Error{where + "the normal image has " + std::to_string(image.normals.size()) +
                 " pixels, not " + std::to_string(pixels)};
  return {};
}

}  // namespace

Status writeExr(const std::filesystem::path& path, const RenderResult& image,
                const ExrWriteOptions& options) {
  if (Status st = checkSizes(path, image); !st) return st;
  // OpenEXR takes a HALF channel from HALF memory only.
  std::vector<Imath::half> rgba(image.linearRgba.size());
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = Imath::half(image.linearRgba[i]);

  return writeFileAtomicallyWith(path, [&](const std::filesystem::path& temp) -> Status {
    try {
      Imf::FrameBuffer fb;
      const size_t rowRgba = 4 * sizeof(Imath::half) * size_t(image.width);
      const char* names[4] = {"R", "G", "B", "A"};
      for (size_t c = 0; c < 4; ++c)
        fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgba.data() + c),
                                       4 * sizeof(Imath::half), rowRgba));
      if (!image.depth.empty())
        fb.insert("Z", Imf::Slice(Imf::FLOAT,
                                  reinterpret_cast<char*>(const_cast<float*>(image.depth.data())),
                                  sizeof(float), sizeof(float) * size_t(image.width)));
      if (!image.normals.empty()) {
        char* base = reinterpret_cast<char*>(const_cast<glm::vec3*>(image.normals.data()));
        const char* axes[3] = {"N.X", "N.Y", "N.Z"};
        for (size_t c = 0; c < 3; ++c)
          fb.insert(axes[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), sizeof(glm::vec3),
                                        sizeof(glm::vec3) * size_t(image.width)));
      }
      Imf::OutputFile file(temp.c_str(), makeHeader(image, options));
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    } catch (const std::exception& e) {
      return Error{path.string() + ": cannot write OpenEXR: " + e.what()};
    }
    return {};
  });
}

}  // namespace mimic
