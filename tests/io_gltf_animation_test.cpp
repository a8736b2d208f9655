// GltfAnimationWriter: files the Khronos validator accepts, read back with tinygltf and decoded
// from the specification (gltf_test_support.h): base + target k reproduces frame k, sparse and
// dense targets decode right, times are frame / fps, the weights select one target per key,
// tolerances bound what is left out, and bad input gives a clear error.
#include "mimic/io/gltf_animation.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gltf_test_support.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace gltf_test;

class GltfAnimation : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_gltf_anim_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

// A w x h grid in the XY plane (mm), facing +Z, with uvs.
TriMesh grid(int w, int h, float spacing = 2.0f) {
  TriMesh m;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      m.positions.push_back({i * spacing - 50.0f, j * spacing + 20.0f, 80.0f});
      m.normals.push_back({0, 0, 1});
      m.uvs.push_back({float(i) / float(w - 1), float(j) / float(h - 1)});
    }
  for (int j = 0; j + 1 < h; ++j)
    for (int i = 0; i + 1 < w; ++i) {
      const uint32_t a = uint32_t(j * w + i), b = a + 1, c = a + uint32_t(w), d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  return m;
}

struct TestFrame {
  int frame;
  std::vector<glm::vec3> positions, normals;
};

// Frame f bumps the vertices of the grid's first `rows` rows along +Z by an amount that
// depends on f and on the vertex, and tilts their normals; the others stay at rest.
TestFrame bumped(const TriMesh& rest, int w, int rows, int f) {
  TestFrame t{f, rest.positions, rest.normals};
  for (size_t v = 0; v < size_t(w * rows) && v < rest.positions.size(); ++v) {
    const float s = std::sin(0.37f * float(v) + 0.21f * float(f));
    t.positions[v].z += 1.5f * s + 0.01f * float(f);
    t.positions[v].x += 0.25f * std::cos(0.1f * float(v * size_t(f)));
    t.normals[v] = glm::normalize(glm::vec3(0.3f * s, 0.1f, 1.0f));
  }
  return t;
}

void expectClose(const std::vector<glm::vec3>& got, const std::vector<glm::vec3>& want,
                 float tolerance, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  float worst = 0.0f;
  size_t at = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    // Float rounding of base + offset, then of the metre-to-millimetre scale.
    const float allowed = tolerance + 4.0f * std::numeric_limits<float>::epsilon() *
                                          std::max(1.0f, glm::length(want[i]));
    const float e = std::max({std::fabs(got[i].x - want[i].x), std::fabs(got[i].y - want[i].y),
                              std::fabs(got[i].z - want[i].z)});
    if (e - allowed > worst) {
      worst = e - allowed;
      at = i;
    }
  }
  EXPECT_LE(worst, 0.0f) << what << ": vertex " << at << " is off by " << worst
                         << " more than allowed";
}

void expectValid(const fs::path& file) {
  const ValidatorRun r = runValidator(file);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"numErrors\":0")) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"numWarnings\":0")) << r.output;
}

Expected<GltfAnimationSummary> writeFrames(const TriMesh& rest, const std::vector<TestFrame>& fs,
                                           const GltfAnimationOptions& o, const fs::path& file) {
  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest, o);
  if (!w) return w.error();
  for (const TestFrame& f : fs)
    if (Status st = w->addFrame(f.frame, f.positions, f.normals); !st) return st.error();
  return w->write(file);
}

TEST_F(GltfAnimation, RoundTripsEveryFrameExactlyWithZeroTolerance) {
  const int w = 20, h = 20;
  const TriMesh rest = grid(w, h);
  std::vector<TestFrame> frames;
  for (int f = 1; f <= 5; ++f) frames.push_back(bumped(rest, w, 4, f));
  GltfAnimationOptions o;
  o.positionTolerance = 0.0;
  o.normalTolerance = 0.0;
  o.fps = 25.0;
  for (const char* name : {"anim.glb", "anim.gltf"}) {
    SCOPED_TRACE(name);
    Expected<GltfAnimationSummary> s = writeFrames(rest, frames, o, path(name));
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->frames, 5u);
    EXPECT_EQ(s->vertices, rest.vertexCount());
    EXPECT_EQ(s->bytes, fs::file_size(path(name)));
    // Only the 80 bumped vertices of each frame are stored, sparse.
    EXPECT_EQ(s->storedPositionOffsets, 5u * 80u);
    EXPECT_EQ(s->storedNormalOffsets, 5u * 80u);
    EXPECT_EQ(s->denseAccessors, 0u);
    EXPECT_EQ(s->maxOmittedPositionOffset, 0.0);
    expectValid(path(name));

    tinygltf::Model m;
    std::string err;
    ASSERT_TRUE(loadModel(path(name), &m, &err)) << err;
    ASSERT_EQ(m.meshes.size(), 1u);
    const tinygltf::Primitive& p = m.meshes[0].primitives.at(0);
    ASSERT_EQ(p.targets.size(), 5u);
    for (int t = 0; t < 5; ++t) {
      const tinygltf::Accessor& a = m.accessors.at(size_t(p.targets[size_t(t)].at("POSITION")));
      EXPECT_TRUE(a.sparse.isSparse);
      EXPECT_EQ(a.sparse.count, 80);
      EXPECT_EQ(a.sparse.indices.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
      expectClose(framePositionsMm(m, t), frames[size_t(t)].positions, 0.0f,
                  "positions of frame " + std::to_string(t + 1));
      expectClose(frameNormals(m, t), frames[size_t(t)].normals, 0.0f,
                  "normals of frame " + std::to_string(t + 1));
    }
    // The base is the rest mesh in metres, with its uvs and triangles.
    const std::vector<glm::vec3> base = decodeVec3(m, attributeAccessor(m, -1, "POSITION"));
    ASSERT_EQ(base.size(), rest.vertexCount());
    for (size_t i = 0; i < base.size(); ++i)
      EXPECT_EQ(base[i], glm::vec3(glm::dvec3(rest.positions[i]) / 1000.0)) << i;
    EXPECT_GE(attributeAccessor(m, -1, "TEXCOORD_0"), 0);
    EXPECT_EQ(m.accessors.at(size_t(p.indices)).count, rest.triangleCount() * 3);
  }
}

TEST_F(GltfAnimation, PartsArePrimitivesSharingTheVerticesAndTheMorphTargets) {
  // The grid's last row of quads as a second part (the mouth's interior of a face): its
  // vertices move in the frames, so the targets must move it as they move the rest.
  const int w = 12, h = 6;
  const TriMesh rest = grid(w, h);
  std::vector<TestFrame> frames;
  for (int f = 1; f <= 3; ++f) frames.push_back(bumped(rest, w, h, f));
  GltfAnimationOptions o;
  o.positionTolerance = 0.0;
  const size_t second = size_t(2 * (w - 1));
  o.parts = {{rest.triangleCount() - second, {"skin", {0.8f, 0.62f, 0.54f}, 0.5f, 0.0f}},
             {second, {"mouth_interior", {0.2f, 0.06f, 0.06f}, 0.9f, 0.0f}}};
  ASSERT_TRUE(writeFrames(rest, frames, o, path("parts.glb")).ok());
  expectValid(path("parts.glb"));
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("parts.glb"), &m, &err)) << err;
  const auto& prims = m.meshes.at(0).primitives;
  ASSERT_EQ(prims.size(), 2u);
  EXPECT_EQ(prims[0].attributes, prims[1].attributes);
  ASSERT_EQ(prims[1].targets.size(), 3u);
  EXPECT_EQ(prims[0].targets, prims[1].targets);  // the same accessors: one animation for both
  EXPECT_EQ(m.materials.at(size_t(prims[1].material)).name, "mouth_interior");
  const auto mouth = decodeTriangles(m, prims[1]);
  const std::vector<std::array<uint32_t, 3>> last(rest.triangles.end() - long(second),
                                                  rest.triangles.end());
  EXPECT_EQ(mouth, last);
  EXPECT_EQ(decodeTriangles(m, prims[0]).size(), rest.triangleCount() - second);
  // The second part's vertices follow every frame.
  for (int t = 0; t < 3; ++t) {
    const std::vector<glm::vec3> at = framePositionsMm(m, t);
    ASSERT_EQ(at.size(), rest.vertexCount());
    for (const auto& tri : mouth)
      for (uint32_t v : tri)
        EXPECT_NEAR(glm::length(at[v] - frames[size_t(t)].positions[v]), 0.0f, 1e-4f);
  }
  // Parts must cover the triangles.
  o.parts[0].triangleCount += 1;
  Expected<GltfAnimationWriter> bad = GltfAnimationWriter::create(rest, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.error().message, HasSubstr("parts"));
}

TEST_F(GltfAnimation, TimesAreFramesOverFpsAndWeightsSelectOneTargetPerKey) {
  const TriMesh rest = grid(8, 8);
  std::vector<TestFrame> frames;
  const std::vector<int> numbers = {3, 4, 7, 20};
  for (int f : numbers) frames.push_back(bumped(rest, 8, 2, f));
  GltfAnimationOptions o;
  o.fps = 30.0;
  o.interpolation = MorphInterpolation::Step;
  o.metadata = {{"scene", "shot.mimic"}, {"scene_frames", {1, 48}}};
  ASSERT_TRUE(writeFrames(rest, frames, o, path("a.glb")).ok());
  expectValid(path("a.glb"));
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("a.glb"), &m, &err)) << err;
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& anim = m.animations[0];
  ASSERT_EQ(anim.channels.size(), 1u);
  EXPECT_EQ(anim.channels[0].target_path, "weights");
  EXPECT_EQ(anim.channels[0].target_node, 0);
  const tinygltf::AnimationSampler& s = anim.samplers.at(0);
  EXPECT_EQ(s.interpolation, "STEP");
  const std::vector<float> times = decodeFloats(m, s.input, 1);
  ASSERT_EQ(times.size(), numbers.size());
  for (size_t k = 0; k < numbers.size(); ++k) EXPECT_EQ(times[k], float(numbers[k] / 30.0));
  const std::vector<float> weights = decodeFloats(m, s.output, 1);
  ASSERT_EQ(weights.size(), numbers.size() * numbers.size());
  for (size_t k = 0; k < numbers.size(); ++k)
    for (size_t t = 0; t < numbers.size(); ++t)
      EXPECT_EQ(weights[k * numbers.size() + t], k == t ? 1.0f : 0.0f) << k << " " << t;
  // The default weights show the first frame; the target names carry the frame numbers.
  EXPECT_EQ(m.meshes[0].weights, (std::vector<double>{1, 0, 0, 0}));
  const tinygltf::Value& names = m.meshes[0].extras.Get("targetNames");
  ASSERT_EQ(names.ArrayLen(), 4u);
  EXPECT_EQ(names.Get(2).Get<std::string>(), "frame_7");
  // Frame rate and range in the asset's extras, with the caller's metadata.
  const tinygltf::Value& meta = m.asset.extras.Get("mimic");
  EXPECT_EQ(meta.Get("fps").GetNumberAsDouble(), 30.0);
  EXPECT_EQ(meta.Get("frame_first").GetNumberAsInt(), 3);
  EXPECT_EQ(meta.Get("frame_last").GetNumberAsInt(), 20);
  EXPECT_EQ(meta.Get("frames").ArrayLen(), 4u);
  EXPECT_EQ(meta.Get("interpolation").Get<std::string>(), "STEP");
  EXPECT_EQ(meta.Get("scene").Get<std::string>(), "shot.mimic");
  EXPECT_EQ(meta.Get("scene_frames").Get(1).GetNumberAsInt(), 48);
}

TEST_F(GltfAnimation, LinearIsTheDefaultInterpolation) {
  const TriMesh rest = grid(4, 4);
  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(w->addFrame(1, rest.positions, rest.normals).ok());
  ASSERT_TRUE(w->write(path("l.gltf")).ok());
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("l.gltf"), &m, &err)) << err;
  EXPECT_EQ(m.animations.at(0).samplers.at(0).interpolation, "LINEAR");
}

TEST_F(GltfAnimation, NegativeFramesShiftTheTimeOrigin) {
  const TriMesh rest = grid(4, 4);
  std::vector<TestFrame> frames = {bumped(rest, 4, 1, -2), bumped(rest, 4, 1, 0),
                                   bumped(rest, 4, 1, 3)};
  GltfAnimationOptions o;
  o.fps = 10.0;
  ASSERT_TRUE(writeFrames(rest, frames, o, path("n.glb")).ok());
  expectValid(path("n.glb"));
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("n.glb"), &m, &err)) << err;
  const std::vector<float> times = decodeFloats(m, m.animations[0].samplers[0].input, 1);
  EXPECT_EQ(times, (std::vector<float>{0.0f, 0.2f, 0.5f}));
  EXPECT_EQ(m.asset.extras.Get("mimic").Get("time_origin_frame").GetNumberAsInt(), -2);
}

TEST_F(GltfAnimation, ToleranceBoundsWhatIsLeftOut) {
  const int w = 16;
  const TriMesh rest = grid(w, 16);
  TestFrame f = bumped(rest, w, 3, 1);
  // Every other vertex drifts by less than the tolerance, as the far skin does in a simulation.
  for (size_t v = size_t(3 * w); v < f.positions.size(); ++v) f.positions[v].y += 4e-4f;
  GltfAnimationOptions o;
  o.positionTolerance = 1e-3;
  Expected<GltfAnimationSummary> s = writeFrames(rest, {f}, o, path("t.glb"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->storedPositionOffsets, size_t(3 * w));
  EXPECT_GT(s->maxOmittedPositionOffset, 3e-4);
  EXPECT_LE(s->maxOmittedPositionOffset, 1e-3);
  expectValid(path("t.glb"));
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("t.glb"), &m, &err)) << err;
  expectClose(framePositionsMm(m, 0), f.positions, 1e-3f, "within the tolerance");
  // With no tolerance the drift is kept: nearly every vertex moves, so the target is dense.
  o.positionTolerance = 0.0;
  s = writeFrames(rest, {f}, o, path("t0.glb"));
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->storedPositionOffsets, rest.vertexCount());
  EXPECT_EQ(s->denseAccessors, 1u);  // positions dense, normals still sparse
  expectValid(path("t0.glb"));
  ASSERT_TRUE(loadModel(path("t0.glb"), &m, &err)) << err;
  const tinygltf::Accessor& a =
      m.accessors.at(size_t(m.meshes[0].primitives[0].targets[0].at("POSITION")));
  EXPECT_FALSE(a.sparse.isSparse);
  EXPECT_GE(a.bufferView, 0);
  expectClose(framePositionsMm(m, 0), f.positions, 0.0f, "dense, exact");
}

TEST_F(GltfAnimation, FrameAtRestHasAnAllZeroTargetWithoutData) {
  const TriMesh rest = grid(6, 6);
  GltfAnimationOptions o;
  o.positionTolerance = 1e-3;
  std::vector<TestFrame> frames = {{1, rest.positions, rest.normals}, bumped(rest, 6, 2, 2)};
  Expected<GltfAnimationSummary> s = writeFrames(rest, frames, o, path("z.glb"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  expectValid(path("z.glb"));
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("z.glb"), &m, &err)) << err;
  const tinygltf::Accessor& a =
      m.accessors.at(size_t(m.meshes[0].primitives[0].targets[0].at("POSITION")));
  EXPECT_EQ(a.bufferView, -1);
  EXPECT_FALSE(a.sparse.isSparse);
  expectClose(framePositionsMm(m, 0), rest.positions, 0.0f, "rest frame");
  expectClose(framePositionsMm(m, 1), frames[1].positions, 1e-3f, "bumped frame");
}

TEST_F(GltfAnimation, LargeMeshesUseUnsignedIntSparseIndices) {
  const int w = 300, h = 220;  // 66,000 vertices: past what an unsigned short can index
  const TriMesh rest = grid(w, h, 0.5f);
  TestFrame f = bumped(rest, w, 5, 1);
  // A moving vertex past index 65535 must decode at the right place.
  f.positions.back().z += 2.0f;
  GltfAnimationOptions o;
  o.positionTolerance = 1e-3;
  ASSERT_TRUE(writeFrames(rest, {f}, o, path("big.glb")).ok());
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(loadModel(path("big.glb"), &m, &err)) << err;
  const tinygltf::Accessor& a =
      m.accessors.at(size_t(m.meshes[0].primitives[0].targets[0].at("POSITION")));
  ASSERT_TRUE(a.sparse.isSparse);
  EXPECT_EQ(a.sparse.indices.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  EXPECT_EQ(a.sparse.count, 5 * w + 1);
  expectClose(framePositionsMm(m, 0), f.positions, 1e-3f, "large mesh");
  expectValid(path("big.glb"));
}

TEST_F(GltfAnimation, BadInputGivesClearErrors) {
  const TriMesh rest = grid(4, 4);
  GltfAnimationOptions bad;
  bad.fps = 0.0;
  EXPECT_THAT(GltfAnimationWriter::create(rest, bad).error().message, HasSubstr("fps"));
  bad = {};
  bad.positionTolerance = -1.0;
  EXPECT_THAT(GltfAnimationWriter::create(rest, bad).error().message,
              HasSubstr("positionTolerance"));
  bad = {};
  bad.metadata = 3;
  EXPECT_THAT(GltfAnimationWriter::create(rest, bad).error().message, HasSubstr("metadata"));
  TriMesh broken = rest;
  broken.triangles[0][1] = 99;
  EXPECT_THAT(GltfAnimationWriter::create(broken).error().message, HasSubstr("rest mesh"));

  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest);
  ASSERT_TRUE(w.ok());
  EXPECT_THAT(w->encode(true).error().message, HasSubstr("no frame"));
  std::vector<glm::vec3> shortList(3);
  EXPECT_THAT(w->addFrame(1, shortList, rest.normals).error().message,
              HasSubstr("frame 1 has 3 positions"));
  std::vector<glm::vec3> nan = rest.positions;
  nan[5].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(w->addFrame(1, nan, rest.normals).error().message,
              HasSubstr("vertex 5 has a non-finite"));
  ASSERT_TRUE(w->addFrame(4, rest.positions, rest.normals).ok());
  EXPECT_THAT(w->addFrame(4, rest.positions, rest.normals).error().message,
              HasSubstr("increasing order"));
  EXPECT_THAT(w->addFrame(2, rest.positions, rest.normals).error().message,
              HasSubstr("frame 2 comes after frame 4"));
  EXPECT_EQ(w->frameCount(), 1u);

  Expected<GltfAnimationSummary> s = w->write(path("x.obj"));
  EXPECT_THAT(s.error().message, HasSubstr(".glb or .gltf"));
  s = w->write(path("missing_dir/x.glb"));
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr("missing_dir"));
}

TEST_F(GltfAnimation, FramesTooCloseInFloatTimeAreRefused) {
  const TriMesh rest = grid(3, 3);
  GltfAnimationOptions o;
  o.fps = 1000.0;
  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest, o);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(w->addFrame(40000000, rest.positions, rest.normals).ok());
  EXPECT_THAT(w->addFrame(40000001, rest.positions, rest.normals).error().message,
              HasSubstr("same time"));
}

TEST_F(GltfAnimation, FrameCountIsCapped) {
  const TriMesh rest = grid(2, 2);
  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest);
  ASSERT_TRUE(w.ok());
  for (size_t f = 0; f < kMaxGltfAnimationFrames; ++f)
    ASSERT_TRUE(w->addFrame(int(f), rest.positions, rest.normals).ok());
  EXPECT_THAT(
      w->addFrame(int(kMaxGltfAnimationFrames), rest.positions, rest.normals).error().message,
      HasSubstr("split the range"));
}

TEST_F(GltfAnimation, WriteIsAtomicAndKeepsTheOldFileOnError) {
  const TriMesh rest = grid(4, 4);
  ASSERT_TRUE(writeFileAtomically(path("keep.glb"), "old").ok());
  Expected<GltfAnimationWriter> w = GltfAnimationWriter::create(rest);
  ASSERT_TRUE(w.ok());
  EXPECT_FALSE(w->write(path("keep.glb")).ok());  // no frame: nothing to write
  EXPECT_EQ(*readFile(path("keep.glb")), "old");
  ASSERT_TRUE(w->addFrame(1, rest.positions, rest.normals).ok());
  ASSERT_TRUE(w->write(path("keep.glb")).ok());
  EXPECT_EQ(readFile(path("keep.glb"))->substr(0, 4), "glTF");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename(), "keep.glb") << "a temporary file was left behind";
}

}  // namespace
}  // namespace mimic
