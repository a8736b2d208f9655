// Tests of writeExr (render/exr_io.h): a sphere rendered offscreen (EGL, llvmpipe) is written
// as OpenEXR; `exrheader` (the openexr package) must list the channels, and reading the file
// back with OpenEXR's own API must give the RenderResult's values: the half colour, the depth
// (checked against the ray-sphere distance too), unit normals, A = 1, and the background's
// +inf depth and zero normal. The header's worldToCamera / worldToNDC must map world points as
// the camera does. Bad inputs are errors naming the file, and leave no file behind.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include <unistd.h>

#include <Imath/ImathMatrix.h>
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "cli_helpers.h"
#include "mimic/render/camera.h"
#include "mimic/render/exr_io.h"
#include "mimic/render/offscreen_renderer.h"
#include "mimic/util/atomic_file.h"
#include "test_meshes.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kWidth = 160, kHeight = 120;
constexpr float kRadius = 50.0f, kEyeDistance = 300.0f;

using testing_meshes::makeSphere;

Camera camera() {
  Camera c;
  c.eye = {0.0f, 0.0f, kEyeDistance};
  c.fovYDegrees = 30.0f;
  c.nearPlane = 100.0f;
  c.farPlane = 600.0f;
  return c;
}

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("mimic_exr_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

struct ReadBack {
  int width = 0, height = 0;
  std::vector<Imath::half> rgba;
  std::vector<float> z, n;
  Imf::Header header;
};

// Reads every channel with OpenEXR's API (independently of the writer).
ReadBack readExr(const fs::path& path) {
  Imf::InputFile file(path.c_str());
  ReadBack r;
  r.header = file.header();
  const Imath::Box2i dw = file.header().dataWindow();
  r.width = dw.max.x - dw.min.x + 1;
  r.height = dw.max.y - dw.min.y + 1;
  const size_t pixels = size_t(r.width) * size_t(r.height);
  r.rgba.resize(4 * pixels);
  r.z.resize(pixels);
  r.n.resize(3 * pixels);
  Imf::FrameBuffer fb;
  const char* rgba[4] = {"R", "G", "B", "A"};
  for (size_t c = 0; c < 4; ++c)
    fb.insert(rgba[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(r.rgba.data() + c),
                                  4 * sizeof(Imath::half), 4 * sizeof(Imath::half) * r.width));
  fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.z.data()), sizeof(float),
                            sizeof(float) * r.width));
  const char* n[3] = {"N.X", "N.Y", "N.Z"};
  for (size_t c = 0; c < 3; ++c)
    fb.insert(n[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.n.data() + c),
                               3 * sizeof(float), 3 * sizeof(float) * r.width));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return r;
}

class ExrTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sphere_ = new TriMesh(makeSphere(kRadius, 48, 96));
    Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(kWidth, kHeight);
    if (!r) {
      error_ = new std::string(r.error().message);
      return;
    }
    RenderScene scene;
    scene.mesh = sphere_;
    scene.camera = camera();
    Expected<RenderResult> image = (*r)->render(scene, RenderOutputs::all());
    if (!image) {
      error_ = new std::string(image.error().message);
      return;
    }
    image_ = new RenderResult(std::move(*image));
  }
  static void TearDownTestSuite() {
    delete image_;
    delete sphere_;
    delete error_;
    image_ = nullptr;
    error_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(image_, nullptr) << "no render through EGL: " << (error_ ? *error_ : "");
  }
  static ExrWriteOptions options() {
    ExrWriteOptions o;
    o.camera = camera();
    o.framesPerSecond = 24.0;
    o.comments = "test sphere";
    return o;
  }

  static TriMesh* sphere_;
  static RenderResult* image_;
  static std::string* error_;
};

TriMesh* ExrTest::sphere_ = nullptr;
RenderResult* ExrTest::image_ = nullptr;
std::string* ExrTest::error_ = nullptr;

TEST_F(ExrTest, ExrheaderListsTheChannels) {
  const fs::path file = tempDir() / "listed.exr";
  ASSERT_TRUE(writeExr(file, *image_, options()).ok());
  if (testing_cli::runShell("command -v exrheader >/dev/null 2>&1").code != 0)
    GTEST_SKIP() << "exrheader is not installed (apt-get install openexr)";
  const testing_cli::CliRun run = testing_cli::runShell("exrheader " + file.string() + " 2>&1");
  ASSERT_EQ(run.code, 0) << run.out;
  for (const char* line :
       {"A, 16-bit floating-point", "B, 16-bit floating-point", "G, 16-bit floating-point",
        "R, 16-bit floating-point", "N.X, 32-bit floating-point", "N.Y, 32-bit floating-point",
        "N.Z, 32-bit floating-point", "Z, 32-bit floating-point"})
    EXPECT_THAT(run.out, HasSubstr(line));
  EXPECT_THAT(run.out, HasSubstr("zip"));
  EXPECT_THAT(run.out, HasSubstr("worldToCamera"));
  EXPECT_THAT(run.out, HasSubstr("worldToNDC"));
  EXPECT_THAT(run.out, HasSubstr("normalSpace (type string): \"world\""));
  EXPECT_THAT(run.out, HasSubstr("dataWindow (type box2i): (0 0) - (159 119)"));
}

TEST_F(ExrTest, ChannelsHoldTheRenderResult) {
  const fs::path file = tempDir() / "values.exr";
  ASSERT_TRUE(writeExr(file, *image_, options()).ok());
  const ReadBack r = readExr(file);
  ASSERT_EQ(r.width, kWidth);
  ASSERT_EQ(r.height, kHeight);
  const size_t pixels = size_t(kWidth) * kHeight;
  size_t onMesh = 0;
  for (size_t p = 0; p < pixels; ++p) {
    for (size_t c = 0; c < 4; ++c)
      ASSERT_EQ(float(r.rgba[4 * p + c]), float(Imath::half(image_->linearRgba[4 * p + c])))
          << "pixel " << p << " channel " << c;
    EXPECT_EQ(float(r.rgba[4 * p + 3]), 1.0f);             // opaque image
    ASSERT_EQ(r.z[p], image_->depth[p]) << "pixel " << p;  // FLOAT: bit for bit
    const glm::vec3 n(r.n[3 * p], r.n[3 * p + 1], r.n[3 * p + 2]);
    ASSERT_EQ(n, image_->normals[p]) << "pixel " << p;
    if (std::isfinite(r.z[p])) {
      ++onMesh;
      EXPECT_NEAR(glm::length(n), 1.0f, 1e-3f) << "pixel " << p;
    } else {
      EXPECT_EQ(r.z[p], std::numeric_limits<float>::infinity());
      EXPECT_EQ(n, glm::vec3(0.0f));
    }
  }
  // The sphere's disc: radius ~ 50 / (300 tan 15deg) * 60 = 37 pixels: about 4300 pixels.
  EXPECT_GT(onMesh, 3500u);
  EXPECT_LT(onMesh, 5200u);
  // Centre: the sphere's nearest point, at eye distance - radius, facing the camera.
  const size_t centre = size_t(kHeight / 2) * kWidth + kWidth / 2;
  EXPECT_NEAR(r.z[centre], kEyeDistance - kRadius, 0.3f);
  EXPECT_NEAR(r.n[3 * centre + 2], 1.0f, 1e-2f);
  EXPECT_GT(float(r.rgba[4 * centre]), float(r.rgba[4 * centre + 2]));  // skin: more red
  // A corner sees the background: its colour is there too, Z is not.
  EXPECT_GT(float(r.rgba[0]), 0.0f);
  EXPECT_TRUE(std::isinf(r.z[0]));
}

TEST_F(ExrTest, HeaderMatricesFollowOpenExrConventions) {
  const fs::path file = tempDir() / "matrices.exr";
  ASSERT_TRUE(writeExr(file, *image_, options()).ok());
  const ReadBack r = readExr(file);
  ASSERT_TRUE(Imf::hasWorldToCamera(r.header));
  ASSERT_TRUE(Imf::hasWorldToNDC(r.header));
  const Imath::M44f toCamera = Imf::worldToCamera(r.header);
  const Imath::M44f toNdc = Imf::worldToNDC(r.header);
  const Camera cam = camera();
  for (const glm::vec3 w :
       {glm::vec3(0.0f), glm::vec3(20.0f, -10.0f, 30.0f), glm::vec3(-35.0f, 25.0f, 10.0f)}) {
    Imath::V3f c, ndc;
    toCamera.multVecMatrix(Imath::V3f(w.x, w.y, w.z), c);
    toNdc.multVecMatrix(Imath::V3f(w.x, w.y, w.z), ndc);
    const std::optional<glm::vec3> px = projectToPixel(cam, kWidth, kHeight, w);
    ASSERT_TRUE(px.has_value());
    // Camera space: +z along the view, so z is the linear depth the Z channel holds.
    EXPECT_NEAR(c.z, px->z, 1e-3f);
    EXPECT_NEAR(c.x, w.x, 1e-3f);  // the camera looks down -Z from +Z: x right, y up
    EXPECT_NEAR(c.y, w.y, 1e-3f);
    EXPECT_NEAR(ndc.x, px->x / kWidth, 1e-5f);
    EXPECT_NEAR(ndc.y, px->y / kHeight, 1e-5f);
  }
  // The nearest point of the sphere, at the centre pixel: camera z = its Z value.
  Imath::V3f c;
  toCamera.multVecMatrix(Imath::V3f(0.0f, 0.0f, kRadius), c);
  EXPECT_NEAR(c.z, r.z[size_t(kHeight / 2) * kWidth + kWidth / 2], 0.3f);
  EXPECT_EQ(Imf::framesPerSecond(r.header), Imf::Rational(24, 1));
  EXPECT_EQ(r.header.typedAttribute<Imf::StringAttribute>("depthUnit").value(), "mm");
  EXPECT_EQ(Imf::comments(r.header), "test sphere");
}

TEST_F(ExrTest, ColourOnlyResultHasNoDepthOrNormalChannels) {
  RenderResult colourOnly = *image_;
  colourOnly.depth.clear();
  colourOnly.normals.clear();
  const fs::path file = tempDir() / "colour.exr";
  ASSERT_TRUE(writeExr(file, colourOnly).ok());
  Imf::InputFile in(file.c_str());
  const Imf::ChannelList& channels = in.header().channels();
  EXPECT_NE(channels.findChannel("R"), nullptr);
  EXPECT_NE(channels.findChannel("A"), nullptr);
  EXPECT_EQ(channels.findChannel("Z"), nullptr);
  EXPECT_EQ(channels.findChannel("N.X"), nullptr);
  EXPECT_FALSE(Imf::hasWorldToCamera(in.header()));
}

TEST_F(ExrTest, SameImageGivesSameBytes) {
  const fs::path dir = tempDir();
  ASSERT_TRUE(writeExr(dir / "a.exr", *image_, options()).ok());
  ASSERT_TRUE(writeExr(dir / "b.exr", *image_, options()).ok());
  Expected<std::string> a = readFile(dir / "a.exr"), b = readFile(dir / "b.exr");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(*a == *b) << "two writes of one image differ";
}

TEST_F(ExrTest, BadInputIsAnErrorNamingTheFileAndLeavesNothing) {
  const fs::path dir = tempDir();
  RenderResult noLinear = *image_;
  noLinear.linearRgba.clear();
  Status st = writeExr(dir / "nolinear.exr", noLinear);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("nolinear.exr"));
  EXPECT_THAT(st.error().message, HasSubstr("linear colour"));
  EXPECT_FALSE(fs::exists(dir / "nolinear.exr"));

  RenderResult shortDepth = *image_;
  shortDepth.depth.resize(10);
  st = writeExr(dir / "short.exr", shortDepth);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("depth image has 10 pixels"));

  st = writeExr(dir / "no_such_dir" / "f.exr", *image_);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("no_such_dir"));

  // A failed write keeps the old file.
  const fs::path keep = dir / "keep.exr";
  ASSERT_TRUE(writeExr(keep, *image_).ok());
  const std::string before = *readFile(keep);
  ASSERT_FALSE(writeExr(keep, noLinear).ok());
  EXPECT_TRUE(*readFile(keep) == before);
}

}  // namespace
}  // namespace mimic
