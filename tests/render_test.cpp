// Tests of mimic_render: camera maths, shader loading, the offscreen renderer (on Mesa's
// llvmpipe through EGL surfaceless, no GPU, no X) and PNG files. Scenes are generated here and
// checked against independent analytic computations: the projected disc of a sphere, the
// ray-sphere intersection depth, the sphere's normal.
//
// These tests need EGL; where it is missing they fail (with EGL's reason), never skip.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include <sys/wait.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "mimic/io/mesh_io.h"
#include "mimic/render/camera.h"
#include "mimic/render/offscreen_renderer.h"
#include "mimic/render/png_io.h"
#include "mimic/render/render_scene.h"
#include "mimic/render/shader_library.h"
#include "mimic/util/atomic_file.h"
#include "test_meshes.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kSize = 256;
constexpr float kRadius = 50.0f;
constexpr float kEyeDistance = 300.0f;
constexpr float kFovY = 30.0f;
const fs::path kShaderDir = fs::path(MIMIC_SOURCE_DIR) / "shaders";

using testing_meshes::makeSphere;

// A square in the XY plane facing +Z, without normals (the renderer computes them).
TriMesh makePlane(float size, int n) {
  TriMesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      m.positions.push_back({size * (float(j) / n - 0.5f), size * (float(i) / n - 0.5f), 0.0f});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const uint32_t a = uint32_t(i * (n + 1) + j), b = a + uint32_t(n) + 1;
      m.triangles.push_back({a, a + 1, b});
      m.triangles.push_back({a + 1, b + 1, b});
    }
  return m;
}

Camera frontCamera() {
  Camera c;
  c.eye = {0.0f, 0.0f, kEyeDistance};
  c.target = {0.0f, 0.0f, 0.0f};
  c.fovYDegrees = kFovY;
  c.nearPlane = 100.0f;
  c.farPlane = 600.0f;
  return c;
}

// Ray through the centre of pixel (x, y) of the front camera, camera space, z = -1.
glm::vec3 pixelRay(int x, int y) {
  const float t = std::tan(glm::radians(kFovY) * 0.5f);
  const float ndcX = 2.0f * (float(x) + 0.5f) / kSize - 1.0f;
  const float ndcY = 1.0f - 2.0f * (float(y) + 0.5f) / kSize;
  return {ndcX * t, ndcY * t, -1.0f};
}

// Linear depth of the sphere along that ray (the ray's parameter, as its z step is -1), or
// infinity on a miss.
float analyticDepth(int x, int y) {
  const glm::vec3 d = pixelRay(x, y), e(0.0f, 0.0f, kEyeDistance);
  const float a = glm::dot(d, d), b = 2.0f * glm::dot(e, d), c = glm::dot(e, e) - kRadius * kRadius;
  const float disc = b * b - 4.0f * a * c;
  if (disc < 0.0f) return std::numeric_limits<float>::infinity();
  return (-b - std::sqrt(disc)) / (2.0f * a);
}

float luminance(const std::vector<uint8_t>& rgba, size_t pixel) {
  return 0.2126f * rgba[4 * pixel] + 0.7152f * rgba[4 * pixel + 1] + 0.0722f * rgba[4 * pixel + 2];
}

glm::ivec3 rgbAt(const RenderResult& r, int x, int y) {
  const size_t p = 4 * r.pixel(x, y);
  return {r.rgba[p], r.rgba[p + 1], r.rgba[p + 2]};
}

// The pixel a world point lands in.
glm::ivec2 pixelOf(const Camera& camera, const glm::vec3& world) {
  const std::optional<glm::vec3> p = projectToPixel(camera, kSize, kSize, world);
  EXPECT_TRUE(p.has_value());
  return p ? glm::ivec2(int(std::floor(p->x)), int(std::floor(p->y))) : glm::ivec2(0);
}

std::unique_ptr<OffscreenRenderer> makeRenderer(const RenderOptions& options = {}) {
  Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(kSize, kSize, options);
  if (!r) ADD_FAILURE() << "cannot create the offscreen renderer: " << r.error().message;
  return r ? std::move(*r) : nullptr;
}

// One renderer for the suite: creating an EGL context and compiling shaders is the slow part.
class RenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sphere_ = new TriMesh(makeSphere(kRadius, 64, 128));
    renderer_ = makeRenderer().release();
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete sphere_;
    renderer_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(renderer_, nullptr) << "no OpenGL through EGL: see the failure above";
  }

  RenderScene sphereScene() const {
    RenderScene s;
    s.mesh = sphere_;
    s.camera = frontCamera();
    return s;
  }
  RenderResult render(const RenderScene& scene,
                      const RenderOutputs& outputs = RenderOutputs::all()) const {
    Expected<RenderResult> r = renderer_->render(scene, outputs);
    EXPECT_TRUE(r.ok()) << r.error().message;
    return r ? std::move(*r) : RenderResult{};
  }

  static TriMesh* sphere_;
  static OffscreenRenderer* renderer_;
};

TriMesh* RenderTest::sphere_ = nullptr;
OffscreenRenderer* RenderTest::renderer_ = nullptr;

// ---------------------------------------------------------------- camera

TEST(CameraTest, FrameBoxSeesEveryCornerFromEveryDirection) {
  const Aabb box{{-70.0f, -100.0f, -40.0f}, {80.0f, 120.0f, 90.0f}};
  for (float yaw : {0.0f, 35.0f, 90.0f, 180.0f, -120.0f})
    for (float pitch : {-60.0f, 0.0f, 30.0f, 90.0f}) {
      FramingOptions options;
      options.yawDegrees = yaw;
      options.pitchDegrees = pitch;
      const Camera c = frameBox(box, 16.0f / 9.0f, options);
      std::string why;
      ASSERT_TRUE(c.validate(&why)) << why;
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 corner((k & 1) ? box.max.x : box.min.x, (k & 2) ? box.max.y : box.min.y,
                               (k & 4) ? box.max.z : box.min.z);
        const std::optional<glm::vec3> p = projectToPixel(c, 1600, 900, corner);
        ASSERT_TRUE(p.has_value()) << "yaw " << yaw << " pitch " << pitch << " corner " << k;
        EXPECT_GE(p->x, 0.0f);
        EXPECT_LE(p->x, 1600.0f);
        EXPECT_GE(p->y, 0.0f);
        EXPECT_LE(p->y, 900.0f);
      }
    }
}

TEST(CameraTest, YawAndPitchPlaceTheEye) {
  const Aabb box{{-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}};
  FramingOptions front;
  const Camera c0 = frameBox(box, 1.0f, front);
  EXPECT_GT(c0.eye.z, 1.0f);
  EXPECT_NEAR(c0.eye.x, 0.0f, 1e-5f);
  FramingOptions left;
  left.yawDegrees = 90.0f;  // the subject's left is +X
  const Camera c1 = frameBox(box, 1.0f, left);
  EXPECT_GT(c1.eye.x, 1.0f);
  EXPECT_NEAR(c1.eye.z, 0.0f, 1e-4f);
  FramingOptions above;
  above.pitchDegrees = 90.0f;
  const Camera c2 = frameBox(box, 1.0f, above);
  EXPECT_GT(c2.eye.y, 1.0f);
  EXPECT_TRUE(c2.validate(nullptr));  // the up vector was swapped away from the view axis
}

TEST(CameraTest, ProjectToPixelMatchesPinholeModel) {
  const Camera c = frontCamera();
  const std::optional<glm::vec3> centre = projectToPixel(c, kSize, kSize, {0.0f, 0.0f, 0.0f});
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, kSize / 2.0f, 1e-3f);
  EXPECT_NEAR(centre->y, kSize / 2.0f, 1e-3f);
  EXPECT_NEAR(centre->z, kEyeDistance, 1e-3f);
  // A point up and to the right, at depth 250: x = f * X / Z in pixels, y measured downward.
  const float f = (kSize / 2.0f) / std::tan(glm::radians(kFovY) / 2.0f);
  const std::optional<glm::vec3> p = projectToPixel(c, kSize, kSize, {20.0f, 10.0f, 50.0f});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, kSize / 2.0f + f * 20.0f / 250.0f, 1e-2f);
  EXPECT_NEAR(p->y, kSize / 2.0f - f * 10.0f / 250.0f, 1e-2f);
  EXPECT_NEAR(p->z, 250.0f, 1e-3f);
  EXPECT_FALSE(projectToPixel(c, kSize, kSize, {0.0f, 0.0f, 400.0f}).has_value());  // behind
}

TEST(CameraTest, ValidateRejectsDegenerateCameras) {
  std::string why;
  Camera c = frontCamera();
  c.target = c.eye;
  EXPECT_FALSE(c.validate(&why));
  EXPECT_THAT(why, HasSubstr("coincide"));
  c = frontCamera();
  c.up = {0.0f, 0.0f, 1.0f};
  EXPECT_FALSE(c.validate(&why));
  EXPECT_THAT(why, HasSubstr("parallel"));
  c = frontCamera();
  c.fovYDegrees = 180.0f;
  EXPECT_FALSE(c.validate(&why));
  c = frontCamera();
  c.nearPlane = 0.0f;
  EXPECT_FALSE(c.validate(&why));
  FramingOptions f;
  f.margin = 0.5f;
  EXPECT_FALSE(f.validate(&why));
  EXPECT_THAT(why, HasSubstr("margin"));
}

// ---------------------------------------------------------------- scene data

TEST(RenderSceneTest, ValidateNamesTheBadElement) {
  const TriMesh sphere = makeSphere(10.0f, 4, 8);
  RenderScene s;
  s.mesh = &sphere;
  s.camera = frontCamera();
  EXPECT_TRUE(s.validate().ok());
  s.lines.push_back({{{0.0f, 0.0f, 0.0f}, {1.0f, NAN, 0.0f}}});
  Status st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("line 0: point 1"));
  s.lines.clear();
  s.vertexColors.assign(3, glm::vec3(1.0f));
  st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("vertexColors"));
  s.vertexColors.clear();
  s.markers.push_back({{0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}, -2.0f});
  st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("marker 0"));
}

TEST(RenderSceneTest, PaletteIsDeterministicAndDistinct) {
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(paletteColor(i), paletteColor(i + 12));
    for (size_t j = 0; j < i; ++j)
      EXPECT_GT(glm::length(paletteColor(i) - paletteColor(j)), 0.2f) << i << " vs " << j;
  }
}

TEST(RenderSceneTest, SrgbTransferRoundTrips) {
  for (float v = 0.0f; v <= 1.0f; v += 0.05f) {
    const glm::vec3 c(v, 0.5f * v, 1.0f - v);
    const glm::vec3 back = linearToSrgb(srgbToLinear(c));
    EXPECT_NEAR(back.x, c.x, 1e-5f);
    EXPECT_NEAR(back.z, c.z, 1e-5f);
  }
  EXPECT_NEAR(srgbToLinear(glm::vec3(0.5f)).x, 0.21404f, 1e-4f);  // IEC 61966-2-1
}

// ---------------------------------------------------------------- shaders

TEST(ShaderLibraryTest, EmbeddedCopiesMatchTheSourceTree) {
  Expected<ShaderLibrary> dir = ShaderLibrary::open(kShaderDir);
  ASSERT_TRUE(dir.ok()) << dir.error().message;
  const ShaderLibrary embedded = ShaderLibrary::embedded();
  size_t files = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(kShaderDir)) {
    if (e.path().extension() != ".glsl") continue;
    ++files;
    const std::string name = e.path().filename().string();
    Expected<std::string> a = dir->source(name), b = embedded.source(name);
    ASSERT_TRUE(b.ok()) << name << " is not embedded: " << b.error().message;
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(*a, *b) << name;
  }
  EXPECT_EQ(files, embeddedShaderNames().size());
  EXPECT_GE(files, 10u);
}

TEST(ShaderLibraryTest, ExpandsIncludesAndDefinesAfterVersion) {
  Expected<ShaderLibrary> lib = ShaderLibrary::open(kShaderDir);
  ASSERT_TRUE(lib.ok());
  Expected<std::string> text = lib->source("mesh.frag.glsl", {"WIREFRAME"});
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(text->rfind("#version 330 core\n#define WIREFRAME 1\n#line 2 0\n", 0), 0u);
  EXPECT_THAT(*text, HasSubstr("uniform Frame"));  // from frame.glsl
  EXPECT_THAT(*text, ::testing::Not(HasSubstr("#include")));
}

TEST(ShaderLibraryTest, DefaultSearchHonoursTheEnvironmentStrictly) {
  Expected<ShaderLibrary> fromTree = ShaderLibrary::open();
  ASSERT_TRUE(fromTree.ok());
  EXPECT_FALSE(fromTree->isEmbedded());  // the source tree's shaders/ exists here
  ASSERT_EQ(setenv("MIMIC_SHADER_DIR", "/nonexistent/env/shaders", 1), 0);
  Expected<ShaderLibrary> fromEnv = ShaderLibrary::open();
  unsetenv("MIMIC_SHADER_DIR");
  ASSERT_FALSE(fromEnv.ok());
  EXPECT_THAT(fromEnv.error().message, HasSubstr("MIMIC_SHADER_DIR"));
  EXPECT_THAT(fromEnv.error().message, HasSubstr("/nonexistent/env/shaders"));
}

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("mimic_render_test_" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(ShaderLibraryTest, MissingDirectoryAndFilesAreErrors) {
  Expected<ShaderLibrary> none = ShaderLibrary::open("/nonexistent/mimic/shaders");
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.error().message, HasSubstr("/nonexistent/mimic/shaders"));
  TempDir dir;
  ASSERT_TRUE(
      writeFileAtomically(dir.path() / "a.glsl", "#version 330 core\n#include \"b.glsl\"\n"));
  Expected<ShaderLibrary> lib = ShaderLibrary::open(dir.path());
  ASSERT_TRUE(lib.ok());
  Expected<std::string> a = lib->source("a.glsl");
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.error().message, HasSubstr("b.glsl"));
  EXPECT_THAT(a.error().message, HasSubstr("a.glsl:2"));
  ASSERT_TRUE(writeFileAtomically(dir.path() / "b.glsl", "#include \"b.glsl\"\n"));
  a = lib->source("a.glsl");
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.error().message, HasSubstr("nested"));
}

// ---------------------------------------------------------------- renderer errors

TEST(RendererErrorTest, BadShaderDirectoryIsAnError) {
  RenderOptions options;
  options.shaderDirectory = "/nonexistent/mimic/shaders";
  Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(64, 64, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("/nonexistent/mimic/shaders"));
}

TEST(RendererErrorTest, ShaderCompileAndLinkErrorsCarryTheLog) {
  TempDir dir;
  for (const fs::directory_entry& e : fs::directory_iterator(kShaderDir))
    fs::copy_file(e.path(), dir.path() / e.path().filename());
  {
    std::ofstream broken(dir.path() / "mesh.frag.glsl", std::ios::app);
    broken << "\nvoid brokenFunction() { undeclaredVariable = 1.0; }\n";
  }
  RenderOptions options;
  options.shaderDirectory = dir.path();
  Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(64, 64, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("mesh.frag.glsl: compile error"));
  EXPECT_THAT(r.error().message, HasSubstr("undeclaredVariable"));  // the driver's log

  fs::remove(dir.path() / "line.geom.glsl");
  fs::copy_file(kShaderDir / "mesh.frag.glsl", dir.path() / "mesh.frag.glsl",
                fs::copy_options::overwrite_existing);
  r = OffscreenRenderer::create(64, 64, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("line.geom.glsl"));
  EXPECT_THAT(r.error().message, HasSubstr("no such file"));

  // A function declared but defined in no stage compiles, and fails at link time.
  fs::copy_file(kShaderDir / "line.geom.glsl", dir.path() / "line.geom.glsl");
  ASSERT_TRUE(writeFileAtomically(dir.path() / "post.frag.glsl",
                                  "#version 330 core\nout vec4 c;\nvec4 undefinedHelper();\n"
                                  "void main() { c = undefinedHelper(); }\n"));
  r = OffscreenRenderer::create(64, 64, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("program post: link error"));
  EXPECT_THAT(r.error().message, HasSubstr("undefinedHelper"));
}

TEST(RendererErrorTest, BadSizesAndOptionsAreErrors) {
  Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(0, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("0x64"));
  r = OffscreenRenderer::create(1 << 20, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("limit"));
  RenderOptions options;
  options.samples = 0;
  r = OffscreenRenderer::create(64, 64, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("samples"));
}

// ---------------------------------------------------------------- contexts

TEST(EglContextTest, SurfacelessAndDevicePlatformsRenderTheSameImage) {
  const TriMesh sphere = makeSphere(kRadius, 16, 32);
  RenderScene s;
  s.mesh = &sphere;
  s.camera = frontCamera();
  std::vector<uint8_t> images[2];
  const EglPlatform platforms[2] = {EglPlatform::Surfaceless, EglPlatform::Device};
  for (int i = 0; i < 2; ++i) {
    RenderOptions options;
    options.platform = platforms[i];
    Expected<std::unique_ptr<OffscreenRenderer>> r = OffscreenRenderer::create(64, 64, options);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->context().platformName(), i == 0 ? "surfaceless" : "device");
    Expected<RenderResult> image = (*r)->render(s);
    ASSERT_TRUE(image.ok()) << image.error().message;
    images[i] = image->rgba;
  }
  // Same driver behind both (llvmpipe here), so the same bytes.
  EXPECT_EQ(images[0], images[1]);
}

TEST(EglContextTest, RenderersShareTheDisplayAndMoveBetweenThreads) {
  const TriMesh sphere = makeSphere(kRadius, 16, 32);
  RenderScene s;
  s.mesh = &sphere;
  s.camera = frontCamera();
  std::unique_ptr<OffscreenRenderer> a = makeRenderer(), b = makeRenderer();
  ASSERT_TRUE(a && b);
  Expected<RenderResult> first = b->render(s);
  ASSERT_TRUE(first.ok());
  a.reset();  // terminating the shared display here would break b
  Expected<RenderResult> second = b->render(s);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_EQ(first->rgba, second->rgba);

  // b is current on this thread: another thread cannot use it until it is released.
  Status elsewhere;
  std::thread([&] { elsewhere = b->draw(s); }).join();
  ASSERT_FALSE(elsewhere.ok());
  EXPECT_THAT(elsewhere.error().message, HasSubstr("eglMakeCurrent"));
  b->releaseContext();
  Expected<RenderResult> moved = Error{"not run"};
  std::thread([&] {
    moved = b->render(s);
    b->releaseContext();
  }).join();
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(moved->rgba, first->rgba);
}

// ---------------------------------------------------------------- rendering

TEST_F(RenderTest, ContextIsCoreProfile) {
  EXPECT_THAT(renderer_->context().glVersion(), HasSubstr("Core Profile"));
  EXPECT_GE(renderer_->samples(), 1);
}

TEST_F(RenderTest, ImageIsNotBlankAndBackgroundIsAGreyGradient) {
  const RenderResult r = render(sphereScene());
  ASSERT_EQ(r.width, kSize);
  ASSERT_EQ(r.rgba.size(), size_t(kSize) * kSize * 4);
  const glm::ivec3 top = rgbAt(r, 2, 2), bottom = rgbAt(r, 2, kSize - 3);
  EXPECT_GT(top.x, bottom.x + 20);  // lighter at the top
  for (const glm::ivec3& c : {top, bottom}) {
    EXPECT_LE(std::abs(c.x - c.y), 3);  // neutral grey
    EXPECT_LE(std::abs(c.y - c.z), 3);
  }
  const glm::ivec3 centre = rgbAt(r, kSize / 2, kSize / 2);
  EXPECT_GT(centre.x, centre.z + 30);  // skin: more red than blue
  for (size_t i = 3; i < r.rgba.size(); i += 4) ASSERT_EQ(r.rgba[i], 255);
}

TEST_F(RenderTest, SilhouetteCoversTheProjectedDiscArea) {
  const RenderResult r = render(sphereScene());
  size_t covered = 0;
  for (float d : r.depth) covered += std::isfinite(d) ? 1 : 0;
  // A sphere seen from distance D subtends asin(R / D); its outline is a circle of radius
  // f tan(asin(R / D)) pixels.
  const float f = (kSize / 2.0f) / std::tan(glm::radians(kFovY) / 2.0f);
  const float radiusPixels = f * std::tan(std::asin(kRadius / kEyeDistance));
  const double expected = M_PI * radiusPixels * radiusPixels;
  EXPECT_NEAR(double(covered) / expected, 1.0, 0.02) << covered << " vs " << expected;
  // The colour image agrees: pixels that differ clearly from the empty background.
  RenderScene empty = sphereScene();
  empty.mesh = nullptr;
  const RenderResult bg = render(empty, RenderOutputs{});
  size_t differing = 0;
  for (size_t p = 0; p < size_t(kSize) * kSize; ++p)
    differing += std::abs(luminance(r.rgba, p) - luminance(bg.rgba, p)) > 2.0f ? 1 : 0;
  EXPECT_NEAR(double(differing) / expected, 1.0, 0.03);
}

TEST_F(RenderTest, KeyLitSideIsBrighterThanTheShadowedSide) {
  for (float side : {1.0f, -1.0f}) {
    RenderScene s = sphereScene();
    s.lights.key.direction = {side, 0.0f, 0.3f};  // camera space: right (+1) or left (-1)
    s.lights.fill.intensity = 0.0f;
    s.lights.rim.intensity = 0.0f;
    const RenderResult r = render(s);
    double right = 0.0, left = 0.0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        if (std::isfinite(r.depth[r.pixel(x, y)]))
          (x >= kSize / 2 ? right : left) += luminance(r.rgba, r.pixel(x, y));
    if (side > 0)
      EXPECT_GT(right, 1.5 * left);
    else
      EXPECT_GT(left, 1.5 * right);
  }
}

TEST_F(RenderTest, AFurrowReadsUnderTheDefaultKeyLight) {
  // A 1 mm deep, 2 mm wide horizontal groove in a 40 mm plane, like a forehead wrinkle seen
  // from 300 mm. The default key comes from above: the groove's lower wall faces it, the
  // upper wall turns away.
  TriMesh plane = makePlane(40.0f, 200);
  for (glm::vec3& p : plane.positions) p.z = -1.0f * std::exp(-(p.y / 2.0f) * (p.y / 2.0f));
  RenderScene s = sphereScene();
  s.mesh = &plane;
  const RenderResult r = render(s, RenderOutputs{});
  auto lum = [&](float y) {
    const glm::ivec2 p = pixelOf(s.camera, {0.0f, y, -1.0f * std::exp(-(y / 2.0f) * (y / 2.0f))});
    return luminance(r.rgba, r.pixel(p.x, p.y));
  };
  const float flat = lum(10.0f), lowerWall = lum(-1.4f), upperWall = lum(1.4f);
  EXPECT_GT(lowerWall, flat + 10.0f);
  EXPECT_LT(upperWall, flat - 20.0f);
  EXPECT_GT(lowerWall - upperWall, 40.0f) << "lower " << lowerWall << " upper " << upperWall;
}

TEST_F(RenderTest, AnInteriorSurfaceFillsAnOpeningWithItsOwnMaterial) {
  // A slit cut out of a plane (like the mouth's strip out of the skin): without an interior
  // the background shows through it; with the strip as the interior it is drawn, dark, on the
  // plane's own vertices.
  TriMesh plane = makePlane(40.0f, 40);
  InteriorSurface slit;
  std::vector<std::array<uint32_t, 3>> skin;
  for (const auto& t : plane.triangles) {
    const glm::vec3 c =
        (plane.positions[t[0]] + plane.positions[t[1]] + plane.positions[t[2]]) / 3.0f;
    (std::abs(c.x) < 10.0f && std::abs(c.y) < 2.0f ? slit.triangles : skin).push_back(t);
  }
  ASSERT_FALSE(slit.triangles.empty());
  plane.triangles = skin;
  RenderScene s = sphereScene();
  s.mesh = &plane;
  const RenderResult open = render(s);
  const glm::ivec2 centre = pixelOf(s.camera, {0.0f, 0.0f, 0.0f});
  const glm::ivec2 beside = pixelOf(s.camera, {0.0f, 8.0f, 0.0f});
  EXPECT_TRUE(std::isinf(open.depth[open.pixel(centre.x, centre.y)]));
  s.interiors = {&slit, 1};
  const RenderResult filled = render(s);
  EXPECT_TRUE(std::isfinite(filled.depth[filled.pixel(centre.x, centre.y)]));
  const float inside = luminance(filled.rgba, filled.pixel(centre.x, centre.y));
  const float skinLum = luminance(filled.rgba, filled.pixel(beside.x, beside.y));
  EXPECT_LT(inside, 0.4f * skinLum) << inside << " vs " << skinLum;
  const size_t k = 4 * filled.pixel(centre.x, centre.y);
  EXPECT_GT(filled.rgba[k], filled.rgba[k + 2]);  // the default interior is a dark red
  // The skin around it is unchanged by the interior.
  EXPECT_EQ(luminance(open.rgba, open.pixel(beside.x, beside.y)), skinLum);
  // Indices past the mesh are refused, naming the interior.
  slit.triangles.push_back({0, 1, uint32_t(plane.positions.size())});
  const Status st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("interior"));
}

TEST_F(RenderTest, SeveralInteriorsAreEachDrawnWithTheirOwnMaterial) {
  // Two slits cut out of a plane, one interior each: a blue one left of the centre, a green
  // one right of it (a mesh file's parts). Each shows its own colour; the second's error
  // messages name it.
  TriMesh plane = makePlane(40.0f, 40);
  InteriorSurface parts[2];
  parts[0].material = {{0.1f, 0.2f, 0.9f}, 0.0f, 0.8f, 0.0f};
  parts[1].material = {{0.1f, 0.9f, 0.2f}, 0.0f, 0.8f, 0.0f};
  std::vector<std::array<uint32_t, 3>> skin;
  for (const auto& t : plane.triangles) {
    const glm::vec3 c =
        (plane.positions[t[0]] + plane.positions[t[1]] + plane.positions[t[2]]) / 3.0f;
    if (std::abs(c.y) < 2.0f && std::abs(c.x) > 2.0f && std::abs(c.x) < 12.0f)
      parts[c.x < 0.0f ? 0 : 1].triangles.push_back(t);
    else
      skin.push_back(t);
  }
  ASSERT_FALSE(parts[0].triangles.empty());
  ASSERT_FALSE(parts[1].triangles.empty());
  plane.triangles = skin;
  RenderScene s = sphereScene();
  s.mesh = &plane;
  s.interiors = parts;
  const RenderResult r = render(s);
  const size_t left = 4 * r.pixel(pixelOf(s.camera, {-7.0f, 0.0f, 0.0f}).x,
                                  pixelOf(s.camera, {-7.0f, 0.0f, 0.0f}).y);
  const size_t right =
      4 * r.pixel(pixelOf(s.camera, {7.0f, 0.0f, 0.0f}).x, pixelOf(s.camera, {7.0f, 0.0f, 0.0f}).y);
  EXPECT_GT(r.rgba[left + 2], r.rgba[left + 1] + 40);    // blue over green
  EXPECT_GT(r.rgba[right + 1], r.rgba[right + 2] + 40);  // green over blue
  EXPECT_GT(r.rgba[right + 1], r.rgba[right] + 40);
  // The same scene with the two swapped swaps the colours: nothing is drawn twice or merged.
  std::swap(parts[0].material, parts[1].material);
  const RenderResult swapped = render(s);
  EXPECT_GT(swapped.rgba[left + 1], swapped.rgba[left + 2] + 40);
  EXPECT_GT(swapped.rgba[right + 2], swapped.rgba[right + 1] + 40);
  parts[1].material.roughness = 0.0f;
  const Status st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("interior 1 material: roughness"));
}

TEST_F(RenderTest, AnInteriorsOwnVerticesAreDrawnWhereTheyAreAndItsShadeDarkensThem) {
  // The slit's triangles again, on vertices of the interior's own 10 mm behind the plane (a
  // cavity's back wall): the opening shows them at their depth, and their shade darkens them.
  TriMesh plane = makePlane(40.0f, 40);
  const uint32_t n = uint32_t(plane.positions.size());
  InteriorSurface back;
  std::vector<std::array<uint32_t, 3>> skin;
  std::map<uint32_t, uint32_t> own;
  for (const auto& t : plane.triangles) {
    const glm::vec3 c =
        (plane.positions[t[0]] + plane.positions[t[1]] + plane.positions[t[2]]) / 3.0f;
    if (!(std::abs(c.x) < 10.0f && std::abs(c.y) < 2.0f)) {
      skin.push_back(t);
      continue;
    }
    std::array<uint32_t, 3> moved;
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = own.try_emplace(t[size_t(k)], n + uint32_t(back.positions.size()));
      if (fresh) back.positions.push_back(plane.positions[t[size_t(k)]] - glm::vec3(0, 0, 10));
      moved[size_t(k)] = it->second;
    }
    back.triangles.push_back(moved);
  }
  plane.triangles = skin;
  RenderScene s = sphereScene();
  s.mesh = &plane;
  s.interiors = {&back, 1};
  const glm::ivec2 centre = pixelOf(s.camera, {0.0f, 0.0f, 0.0f});
  const glm::ivec2 beside = pixelOf(s.camera, {0.0f, 8.0f, 0.0f});
  const RenderResult lit = render(s);
  const size_t c = lit.pixel(centre.x, centre.y);
  const float planeDepth = lit.depth[lit.pixel(beside.x, beside.y)];
  EXPECT_NEAR(lit.depth[c] - planeDepth, 10.0f, 0.5f);  // the camera looks along -Z
  back.shade.assign(back.positions.size(), 0.25f);
  const RenderResult shaded = render(s);
  const float a = luminance(lit.rgba, c), b = luminance(shaded.rgba, c);
  EXPECT_LT(b, 0.6f * a) << a << " -> " << b;
  EXPECT_EQ(shaded.depth[c], lit.depth[c]);
  // Bad own data is refused, naming what is wrong.
  back.shade.pop_back();
  Status st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("shade"));
  back.shade.push_back(1.5f);
  st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("shade"));
  back.shade.clear();
  back.positions[0].x = std::nanf("");
  st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("interior: position 0"));
  back.positions[0].x = 0.0f;
  back.triangles.push_back({0, 1, n + uint32_t(back.positions.size())});
  st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("its own"));
}

TEST_F(RenderTest, WorldSpaceLightsDoNotTurnWithTheCamera) {
  RenderScene s = sphereScene();
  s.lights.cameraRelative = false;
  s.lights.key.direction = {1.0f, 0.0f, 0.0f};  // world +X
  s.lights.fill.intensity = s.lights.rim.intensity = 0.0f;
  s.camera.eye = {0.0f, 0.0f, -kEyeDistance};  // from behind: world +X is on the image's left
  const RenderResult r = render(s);
  const int dx = int(0.6f * 80.0f);
  EXPECT_GT(luminance(r.rgba, r.pixel(kSize / 2 - dx, kSize / 2)),
            luminance(r.rgba, r.pixel(kSize / 2 + dx, kSize / 2)) + 40.0f);
}

TEST_F(RenderTest, DepthIsLinearDistanceAlongTheViewAxis) {
  const RenderResult r = render(sphereScene());
  ASSERT_EQ(r.depth.size(), size_t(kSize) * kSize);
  EXPECT_TRUE(std::isinf(r.depth[r.pixel(0, 0)]));
  float previous = 0.0f;
  // From the centre outward along a row the surface recedes: depth grows.
  for (int x = kSize / 2; x < kSize / 2 + 64; x += 4) {
    const float d = r.depth[r.pixel(x, kSize / 2)];
    EXPECT_NEAR(d, analyticDepth(x, kSize / 2), 0.1f) << "x " << x;
    EXPECT_GT(d, previous);
    previous = d;
  }
  EXPECT_NEAR(r.depth[r.pixel(kSize / 2, kSize / 2)], kEyeDistance - kRadius, 0.1f);
  for (int y = 70; y < 190; y += 17) {
    const float d = r.depth[r.pixel(100, y)];
    EXPECT_NEAR(d, analyticDepth(100, y), 0.1f) << "y " << y;
  }
}

TEST_F(RenderTest, NormalsAreTheSpheresNormals) {
  const RenderResult r = render(sphereScene());
  const glm::vec3 centre = r.normals[r.pixel(kSize / 2, kSize / 2)];
  EXPECT_GT(glm::dot(centre, glm::vec3(0.0f, 0.0f, 1.0f)), 0.999f);  // faces the camera
  EXPECT_EQ(r.normals[r.pixel(0, 0)], glm::vec3(0.0f));
  for (int y = 80; y < 180; y += 20)
    for (int x = 80; x < 180; x += 20) {
      const float depth = analyticDepth(x, y);
      if (!std::isfinite(depth)) continue;
      const glm::vec3 hit = glm::vec3(0.0f, 0.0f, kEyeDistance) + depth * pixelRay(x, y);
      EXPECT_GT(glm::dot(r.normals[r.pixel(x, y)], hit / kRadius), 0.999f) << x << "," << y;
    }
}

TEST(RendererOptionsTest, ViewSpaceNormalsFollowTheCamera) {
  RenderOptions options;
  options.normalSpace = NormalSpace::View;
  std::unique_ptr<OffscreenRenderer> renderer = makeRenderer(options);
  ASSERT_NE(renderer, nullptr);
  const TriMesh sphere = makeSphere(kRadius, 32, 64);
  RenderScene s;
  s.mesh = &sphere;
  s.camera = frontCamera();
  s.camera.eye = {kEyeDistance, 0.0f, 0.0f};  // from +X: the world normal there is +X
  Expected<RenderResult> r = renderer->render(s, {false, false, false, true});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->rgba.empty());
  EXPECT_GT(glm::dot(r->normals[r->pixel(kSize / 2, kSize / 2)], glm::vec3(0.0f, 0.0f, 1.0f)),
            0.999f);
  // Up in the image is +y in view space.
  const glm::vec3 upper = r->normals[r->pixel(kSize / 2, kSize / 2 - 60)];
  EXPECT_GT(upper.y, 0.5f);
}

TEST_F(RenderTest, LinearColourEncodesToTheSrgbImage) {
  const RenderResult r = render(sphereScene());
  ASSERT_EQ(r.linearRgba.size(), r.rgba.size());
  for (size_t p = 0; p < size_t(kSize) * kSize; p += 97) {
    const glm::vec3 lin(r.linearRgba[4 * p], r.linearRgba[4 * p + 1], r.linearRgba[4 * p + 2]);
    const glm::vec3 srgb = linearToSrgb(lin) * 255.0f;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(srgb[c], r.rgba[4 * p + c], 1.01f) << "pixel " << p;
  }
}

TEST_F(RenderTest, PolylineInFrontShowsItsColourAndHiddenOneDoesNot) {
  RenderScene s = sphereScene();
  const RenderResult plain = render(s);
  Polyline front;
  front.points = {{-30.0f, 10.0f, kRadius + 10.0f}, {30.0f, 10.0f, kRadius + 10.0f}};
  front.color = {0.0f, 1.0f, 0.0f};
  front.widthPixels = 5.0f;
  Polyline hidden;
  hidden.points = {{-30.0f, -10.0f, -kRadius - 10.0f}, {30.0f, -10.0f, -kRadius - 10.0f}};
  hidden.color = {1.0f, 0.0f, 1.0f};
  hidden.widthPixels = 5.0f;
  s.lines = {front, hidden};
  const RenderResult r = render(s);
  const glm::ivec2 pf = pixelOf(s.camera, {0.0f, 10.0f, kRadius + 10.0f});
  EXPECT_EQ(rgbAt(r, pf.x, pf.y), glm::ivec3(0, 255, 0));
  const glm::ivec2 ph = pixelOf(s.camera, {0.0f, -10.0f, -kRadius - 10.0f});
  EXPECT_EQ(rgbAt(r, ph.x, ph.y), rgbAt(plain, ph.x, ph.y));  // untouched by the hidden line
  // The depth and normal images show the mesh only.
  EXPECT_EQ(r.depth, plain.depth);

  s.lines[1].alwaysOnTop = true;
  const RenderResult onTop = render(s);
  EXPECT_EQ(rgbAt(onTop, ph.x, ph.y), glm::ivec3(255, 0, 255));
  // Width: the line covers about 5 pixels across, not 1 and not 15.
  int covered = 0;
  for (int dy = -8; dy <= 8; ++dy) covered += rgbAt(r, pf.x, pf.y + dy) == glm::ivec3(0, 255, 0);
  EXPECT_GE(covered, 3);
  EXPECT_LE(covered, 6);
}

TEST_F(RenderTest, PolylineOnTheSurfaceIsVisibleOnlyOnTheNearSide) {
  RenderScene s = sphereScene();
  Polyline circle;  // the equator, its vertices on the sphere, its chords just inside it
  for (int k = 0; k < 48; ++k) {
    const float a = 2.0f * float(M_PI) * float(k) / 48.0f;
    circle.points.push_back({kRadius * std::sin(a), 0.0f, kRadius * std::cos(a)});
  }
  circle.closed = true;
  circle.color = {1.0f, 0.0f, 0.0f};
  circle.widthPixels = 3.0f;
  s.lines = {circle};
  const RenderResult r = render(s);
  // Midway along a chord on the near side: the chord dips inside the sphere, and the depth
  // offset still lets it win.
  const float mid = 2.0f * float(M_PI) * 0.5f / 48.0f;
  const glm::vec3 onChord =
      0.5f * (glm::vec3(0.0f, 0.0f, kRadius) +
              glm::vec3(kRadius * std::sin(2 * mid), 0.0f, kRadius * std::cos(2 * mid)));
  const glm::ivec2 p = pixelOf(s.camera, onChord);
  EXPECT_EQ(rgbAt(r, p.x, p.y), glm::ivec3(255, 0, 0));
  // The far half projects onto the same row; nowhere on the visible disc away from the near
  // half's projection does red appear.
  const glm::ivec2 above = pixelOf(s.camera, {0.0f, 12.0f, kRadius});
  EXPECT_NE(rgbAt(r, above.x, above.y), glm::ivec3(255, 0, 0));
}

TEST_F(RenderTest, MarkersAreDiscsHiddenBehindTheSurface) {
  RenderScene s = sphereScene();
  const RenderResult plain = render(s, RenderOutputs{});
  Marker visible{{0.0f, 0.0f, kRadius}, {1.0f, 1.0f, 0.0f}, 6.0f};
  Marker hidden{{20.0f, 20.0f, -kRadius}, {0.0f, 1.0f, 1.0f}, 6.0f};
  s.markers = {visible, hidden};
  const RenderResult r = render(s, RenderOutputs{});
  const glm::ivec2 pv = pixelOf(s.camera, visible.position);
  EXPECT_EQ(rgbAt(r, pv.x, pv.y), glm::ivec3(255, 255, 0));
  EXPECT_NE(rgbAt(r, pv.x + 9, pv.y), glm::ivec3(255, 255, 0));  // radius 6, not more
  const glm::ivec2 ph = pixelOf(s.camera, hidden.position);
  EXPECT_EQ(rgbAt(r, ph.x, ph.y), rgbAt(plain, ph.x, ph.y));
  s.markers[1].alwaysOnTop = true;
  const RenderResult onTop = render(s, RenderOutputs{});
  EXPECT_EQ(rgbAt(onTop, ph.x, ph.y), glm::ivec3(0, 255, 255));
}

TEST_F(RenderTest, SameSceneTwiceIsByteIdentical) {
  RenderScene s = sphereScene();
  s.lines.push_back({{{-60.0f, 0.0f, 60.0f}, {60.0f, 30.0f, 60.0f}}, {0.2f, 0.4f, 1.0f}, 3.0f});
  s.markers.push_back({{10.0f, 10.0f, 48.0f}});
  s.wireframe = true;
  const RenderResult a = render(s);
  const RenderResult b = render(s);
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.linearRgba, b.linearRgba);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.normals, b.normals);
}

TEST_F(RenderTest, UpdatedVerticesRenderAsAFreshRendererWould) {
  TriMesh moving = makeSphere(kRadius, 24, 48);
  RenderScene s = sphereScene();
  s.mesh = &moving;
  const RenderResult before = render(s);
  const size_t topologyUploads = renderer_->topologyUploads();
  for (glm::vec3& p : moving.positions) p = glm::vec3(1.2f * p.x, 0.8f * p.y, p.z + 5.0f);
  moving.normals.clear();  // computed by the renderer
  const RenderResult after = render(s);
  EXPECT_NE(before.rgba, after.rgba);
  EXPECT_EQ(renderer_->topologyUploads(), topologyUploads);  // only vertex data went up
  std::unique_ptr<OffscreenRenderer> fresh = makeRenderer();
  ASSERT_NE(fresh, nullptr);
  Expected<RenderResult> reference = fresh->render(s, RenderOutputs::all());
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  EXPECT_EQ(after.rgba, reference->rgba);
  EXPECT_EQ(after.depth, reference->depth);
  // Then a mesh of another topology in the same buffers, and back.
  const TriMesh plane = makePlane(80.0f, 10);
  s.mesh = &plane;
  const RenderResult planeImage = render(s);
  EXPECT_EQ(renderer_->topologyUploads(), topologyUploads + 1);
  EXPECT_NEAR(planeImage.depth[planeImage.pixel(kSize / 2, kSize / 2)], kEyeDistance, 0.01f);
  s.mesh = &moving;
  EXPECT_EQ(render(s).rgba, after.rgba);
}

TEST_F(RenderTest, ResultStorageIsReusedAcrossFrames) {
  RenderScene s = sphereScene();
  RenderResult result;
  ASSERT_TRUE(renderer_->render(s, RenderOutputs::all(), &result).ok());
  const uint8_t* pixels = result.rgba.data();
  const float* depth = result.depth.data();
  ASSERT_TRUE(renderer_->render(s, RenderOutputs::all(), &result).ok());
  EXPECT_EQ(result.rgba.data(), pixels);
  EXPECT_EQ(result.depth.data(), depth);
  // Asking for more than was drawn is an error, not stale data.
  ASSERT_TRUE(renderer_->draw(s, RenderOutputs{}).ok());
  Status st = renderer_->readBack(RenderOutputs::all(), &result);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("did not produce"));
}

TEST_F(RenderTest, WireframeAndVertexColoursChangeTheSurface) {
  RenderScene s = sphereScene();
  const RenderResult plain = render(s, RenderOutputs{});
  s.wireframe = true;
  const RenderResult wire = render(s, RenderOutputs{});
  size_t darker = 0;
  for (size_t p = 0; p < size_t(kSize) * kSize; ++p)
    darker += luminance(wire.rgba, p) + 30.0f < luminance(plain.rgba, p) ? 1 : 0;
  EXPECT_GT(darker, 500u);  // edges drawn
  s.wireframe = false;
  s.vertexColors.assign(sphere_->vertexCount(), glm::vec3(0.2f, 0.2f, 1.0f));
  const RenderResult blue = render(s, RenderOutputs{});
  const glm::ivec3 c = rgbAt(blue, kSize / 2, kSize / 2);
  EXPECT_GT(c.z, c.x);  // blue now dominates the skin's red
}

TEST_F(RenderTest, InvalidSceneIsAnErrorNotACrash) {
  RenderScene s = sphereScene();
  s.markers.push_back({{NAN, 0.0f, 0.0f}});
  Expected<RenderResult> r = renderer_->render(s);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("marker 0"));
  s = sphereScene();
  s.camera.up = glm::vec3(0.0f);
  EXPECT_FALSE(renderer_->render(s).ok());
}

TEST_F(RenderTest, ResizeChangesTheOutputSize) {
  ASSERT_TRUE(renderer_->resize(96, 48).ok());
  Expected<RenderResult> r = renderer_->render(sphereScene(), RenderOutputs::all());
  ASSERT_TRUE(renderer_->resize(kSize, kSize).ok());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->width, 96);
  EXPECT_EQ(r->height, 48);
  EXPECT_EQ(r->rgba.size(), 96u * 48u * 4u);
  EXPECT_EQ(r->depth.size(), 96u * 48u);
  EXPECT_FALSE(renderer_->resize(0, 10).ok());
}

// ---------------------------------------------------------------- PNG

TEST(PngTest, WriteThenReadRoundTrips) {
  TempDir dir;
  const int w = 37, h = 19;  // odd sizes catch row-stride mistakes
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  std::mt19937 rng(7);
  for (uint8_t& b : rgba) b = uint8_t(rng() & 0xff);
  const fs::path path = dir.path() / "image.png";
  Status st = writePng(path, w, h, rgba);
  ASSERT_TRUE(st.ok()) << st.error().message;
  Expected<RgbaImage> back = readPng(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->width, w);
  EXPECT_EQ(back->height, h);
  EXPECT_EQ(back->rgba, rgba);
  // Only the PNG itself is left: the temporary file was renamed.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST_F(RenderTest, RenderedImageSurvivesAPngRoundTrip) {
  TempDir dir;
  const RenderResult r = render(sphereScene(), RenderOutputs{});
  ASSERT_TRUE(writePng(dir.path() / "sphere.png", r.width, r.height, r.rgba).ok());
  Expected<RgbaImage> back = readPng(dir.path() / "sphere.png");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->rgba, r.rgba);
}

TEST(PngTest, BadInputsAreErrorsNamingThePath) {
  TempDir dir;
  Status st = writePng(dir.path() / "a.png", 4, 4, std::vector<uint8_t>(10));
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("a.png"));
  st = writePng(dir.path() / "missing" / "b.png", 1, 1, std::vector<uint8_t>(4));
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("missing"));
  ASSERT_TRUE(writeFileAtomically(dir.path() / "c.png", "not a png at all"));
  Expected<RgbaImage> img = readPng(dir.path() / "c.png");
  ASSERT_FALSE(img.ok());
  EXPECT_THAT(img.error().message, HasSubstr("c.png"));
  EXPECT_FALSE(readPng(dir.path() / "none.png").ok());
}

// ---------------------------------------------------------------- mimic snapshot

struct CommandResult {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

CommandResult runMimic(const std::string& arguments, const fs::path& dir) {
  const fs::path log = dir / "output.txt";
  const std::string command =
      std::string("'") + MIMIC_BINARY + "' " + arguments + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  CommandResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  Expected<std::string> text = readFile(log);
  if (text) r.output = *text;
  return r;
}

// OFF is the simplest format readMesh knows; writing it here keeps the test independent of
// the mesh writers.
void writeOff(const fs::path& path, const TriMesh& mesh) {
  std::string text = "OFF\n" + std::to_string(mesh.vertexCount()) + " " +
                     std::to_string(mesh.triangleCount()) + " 0\n";
  for (const glm::vec3& p : mesh.positions)
    text += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  for (const auto& t : mesh.triangles)
    text += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
            "\n";
  ASSERT_TRUE(writeFileAtomically(path, text));
}

TEST(SnapshotCommandTest, RendersTheMeshWithWrinklesAndPoints) {
  TempDir dir;
  TriMesh sphere = makeSphere(kRadius, 32, 64);
  sphere.normals.clear();
  writeOff(dir.path() / "sphere.off", sphere);
  // The format `mimic export-wrinkles` writes; a line across the front, a point below it.
  ASSERT_TRUE(writeFileAtomically(dir.path() / "face.json", R"({"units": "mm",
      "wrinkles": {"a_first": [[-30, 10, 60], [30, 10, 60]], "b_second": [[-30, -5, 60], [30, -5, 60]]},
      "points": {"chin": [0, -25, 43.3]}})"));
  const CommandResult r =
      runMimic("snapshot '" + (dir.path() / "sphere.off").string() + "' --out '" +
                   (dir.path() / "shot.png").string() + "' --size 200x150 --lines '" +
                   (dir.path() / "face.json").string() + "' --markers '" +
                   (dir.path() / "face.json").string() + "' --line-width 5 --marker-radius 6",
               dir.path());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  Expected<RgbaImage> image = readPng(dir.path() / "shot.png");
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->width, 200);
  ASSERT_EQ(image->height, 150);
  // The command frames the mesh's box from the front; the same camera finds the overlays.
  const Camera camera = frameBox(boundingBox(sphere.positions), 200.0f / 150.0f);
  auto colourAt = [&](const glm::vec3& world) {
    const std::optional<glm::vec3> p = projectToPixel(camera, 200, 150, world);
    EXPECT_TRUE(p.has_value());
    const size_t i = 4 * (size_t(p->y) * 200 + size_t(p->x));
    return glm::ivec3(image->rgba[i], image->rgba[i + 1], image->rgba[i + 2]);
  };
  // Palette colours in the names' sorted order.
  const glm::ivec3 first = glm::ivec3(glm::round(paletteColor(0) * 255.0f));
  const glm::ivec3 second = glm::ivec3(glm::round(paletteColor(1) * 255.0f));
  const glm::ivec3 a = colourAt({0.0f, 10.0f, 60.0f}), b = colourAt({0.0f, -5.0f, 60.0f});
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a[c], first[c], 2);
    EXPECT_NEAR(b[c], second[c], 2);
  }
  const glm::ivec3 chin = colourAt({0.0f, -25.0f, 43.3f});
  EXPECT_GT(chin.x, 240);  // the marker's yellow
  EXPECT_GT(chin.y, 200);
  EXPECT_LT(chin.z, 60);
}

TEST(SnapshotCommandTest, AFilesPartsAreDrawnWithTheirMaterials) {
  // A sphere whose front cap is a second part: in a GLB with a blue material it shows blue;
  // in an OBJ (names only) named as Mimic's mouth interior it shows that dark red; without
  // parts (OFF) it is skin like the rest.
  TempDir dir;
  TriMesh sphere = makeSphere(kRadius, 32, 64);
  std::vector<std::array<uint32_t, 3>> body, cap;
  for (const auto& t : sphere.triangles) {
    const float z =
        (sphere.positions[t[0]].z + sphere.positions[t[1]].z + sphere.positions[t[2]].z) / 3.0f;
    (z > 0.8f * kRadius ? cap : body).push_back(t);
  }
  ASSERT_FALSE(cap.empty());
  sphere.triangles = body;
  sphere.triangles.insert(sphere.triangles.end(), cap.begin(), cap.end());
  MeshWriteOptions blue;
  blue.parts = {{body.size(), {"skin", {0.8f, 0.62f, 0.54f}, 0.5f, 0.0f}},
                {cap.size(), {"paint", {0.1f, 0.2f, 0.9f}, 0.6f, 0.0f}}};
  ASSERT_TRUE(writeMesh(dir.path() / "parts.glb", sphere, blue));
  MeshWriteOptions mouth = blue;
  mouth.parts[1].material.name = "mouth_interior";
  ASSERT_TRUE(writeMesh(dir.path() / "parts.obj", sphere, mouth));
  ASSERT_TRUE(writeMesh(dir.path() / "plain.off", sphere));
  auto centre = [&](const char* file) {
    const CommandResult r = runMimic("snapshot '" + (dir.path() / file).string() + "' --out '" +
                                         (dir.path() / "shot.png").string() + "' --size 120x120",
                                     dir.path());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    Expected<RgbaImage> image = readPng(dir.path() / "shot.png");
    EXPECT_TRUE(image.ok());
    if (!image) return glm::ivec3(-1);
    const size_t i = 4 * (60 * 120 + 60);
    return glm::ivec3(image->rgba[i], image->rgba[i + 1], image->rgba[i + 2]);
  };
  const glm::ivec3 skin = centre("plain.off"), painted = centre("parts.glb"),
                   inside = centre("parts.obj");
  EXPECT_GT(skin.r, skin.b + 40) << skin.r << " " << skin.b;
  EXPECT_GT(painted.b, painted.r + 40) << painted.r << " " << painted.b;
  EXPECT_GT(inside.r, inside.b + 5) << inside.r << " " << inside.b;  // a dark red
  EXPECT_LT(inside.r + inside.g + inside.b, (skin.r + skin.g + skin.b) / 3);
}

TEST(SnapshotCommandTest, BadInputsFailNamingTheFile) {
  TempDir dir;
  TriMesh sphere = makeSphere(kRadius, 8, 16);
  writeOff(dir.path() / "sphere.off", sphere);
  const std::string mesh = "'" + (dir.path() / "sphere.off").string() + "'";
  const std::string out = " --out '" + (dir.path() / "shot.png").string() + "'";

  CommandResult r =
      runMimic("snapshot '" + (dir.path() / "none.obj").string() + "'" + out, dir.path());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.output, HasSubstr("none.obj"));

  ASSERT_TRUE(writeFileAtomically(dir.path() / "lines.json",
                                  R"({"wrinkles": {"w": [[0, 0, 0], [1, "x", 2]]}})"));
  r = runMimic("snapshot " + mesh + out + " --lines '" + (dir.path() / "lines.json").string() + "'",
               dir.path());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.output, HasSubstr("lines.json"));
  EXPECT_THAT(r.output, HasSubstr("/wrinkles/w/1"));

  ASSERT_TRUE(writeFileAtomically(dir.path() / "points.json", R"({"wrinkles": {}})"));
  r = runMimic(
      "snapshot " + mesh + out + " --markers '" + (dir.path() / "points.json").string() + "'",
      dir.path());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.output, HasSubstr("points.json: /points"));

  ASSERT_TRUE(writeFileAtomically(dir.path() / "broken.json", "{\"wrinkles\": "));
  r = runMimic(
      "snapshot " + mesh + out + " --lines '" + (dir.path() / "broken.json").string() + "'",
      dir.path());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.output, HasSubstr("broken.json"));

  r = runMimic("snapshot " + mesh + out + " --size 100by100", dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_THAT(r.output, HasSubstr("--size"));
  r = runMimic("snapshot " + mesh + out + " --pitch 120", dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(fs::exists(dir.path() / "shot.png"));  // nothing written on failure
}

}  // namespace
}  // namespace mimic
