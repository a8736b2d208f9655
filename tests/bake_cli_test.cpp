// mimic bake: the file passes Khronos' validator; read back with tinygltf, base + target k is
// the frame evaluator's frame k; times are frame / fps; a partial bake equals the same frames
// of a full one; bad scenes and arguments exit 2 (or 1) with a clear message and no file.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "gltf_test_support.h"
#include "mimic/anim/frame_evaluator.h"
#include "mimic/anim/scene.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing_cli::runMimic;
using namespace gltf_test;

// A quarter second at 24 fps: the inner brows rise (forehead wrinkles bulge) while the face
// ages, so both the simulation and the bulges move vertices.
constexpr const char* kScene = R"({
  "format": "mimic-scene", "version": 1, "fps": 24.0, "frames": [1, 6],
  "channels": [
    {"target": "action:frontalis_inner_l", "keys": [{"t": 0.0, "v": 0.0}, {"t": 0.25, "v": 1.5}]},
    {"target": "action:frontalis_inner_r", "keys": [{"t": 0.0, "v": 0.0}, {"t": 0.25, "v": 1.5}]},
    {"target": "age", "keys": [{"t": 0.0, "v": 40.0}, {"t": 0.25, "v": 70.0}]}
  ]
})";
constexpr int kDensity = 2;  // a coarse sprung mesh keeps the test fast; the code path is the same

class BakeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_bake_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(path("shot.mimic")) << kScene;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  testing_cli::CliRun bake(const std::string& out, const std::string& extra) const {
    return runMimic("bake " + path("shot.mimic") + " --out " + path(out) + " --density " +
                    std::to_string(kDensity) + " " + extra);
  }

  fs::path dir_;
};

tinygltf::Model load(const std::string& file) {
  tinygltf::Model m;
  std::string err;
  EXPECT_TRUE(loadModel(file, &m, &err)) << file << ": " << err;
  return m;
}

void expectValid(const std::string& file) {
  const ValidatorRun r = runValidator(file);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"numErrors\":0")) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"numWarnings\":0")) << r.output;
}

// Float rounding of base + offset in metres, then of the scale back to millimetres.
void expectWithinFloatPrecision(const std::vector<glm::vec3>& got,
                                const std::vector<glm::vec3>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  size_t bad = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const float allowed =
        4.0f * std::numeric_limits<float>::epsilon() * std::max(1.0f, glm::length(want[i]));
    for (int c = 0; c < 3; ++c)
      if (!(std::fabs(got[i][c] - want[i][c]) <= allowed)) ++bad;
  }
  EXPECT_EQ(bad, 0u) << what;
}

TEST_F(BakeCli, FileIsValidAndEveryTargetIsTheEvaluatorsFrame) {
  const testing_cli::CliRun r =
      bake("shot.glb", "--frames 1-6 --tolerance 0 --normal-tolerance 0 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["bytes"].get<size_t>(), fs::file_size(path("shot.glb")));
  expectValid(path("shot.glb"));

  Expected<Scene> scene = loadScene(path("shot.mimic"));
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  FrameEvaluatorOptions o;
  o.tessellation.samplesPerPatch = kDensity;
  Expected<FrameEvaluator> ev = FrameEvaluator::create(*scene, referenceMask(), o);
  ASSERT_TRUE(ev.ok()) << ev.error().message;

  const tinygltf::Model m = load(path("shot.glb"));
  const auto& prims = m.meshes.at(0).primitives;
  ASSERT_EQ(prims.size(), 2u);  // the skin, the mouth's interior
  ASSERT_EQ(prims.at(0).targets.size(), 6u);
  EXPECT_EQ(prims[0].targets, prims[1].targets);  // one animation moves both
  EXPECT_EQ(m.materials.at(size_t(prims[1].material)).name, "mouth_interior");
  // The grid's vertices, then the mouth cavity's, which every frame moves with the lips.
  const MouthCavity cavity = *MouthCavity::create(ev->restMesh());
  EXPECT_EQ(decodeTriangles(m, prims[1]), cavity.triangles());
  EXPECT_EQ(decodeVec3(m, attributeAccessor(m, -1, "POSITION")).size(),
            ev->restMesh().mesh.vertexCount() + cavity.vertexCount());
  size_t moved = 0;
  for (int f = 1; f <= 6; ++f) {
    Expected<FrameResult> frame = ev->evaluate(f);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    std::vector<glm::vec3> positions = frame->positions, own;
    cavity.place(frame->positions, &own);
    positions.insert(positions.end(), own.begin(), own.end());
    std::vector<glm::vec3> normals = frame->normals;
    const std::vector<glm::vec3> ownNormals = cavity.normals(positions);
    normals.insert(normals.end(), ownNormals.begin(), ownNormals.end());
    expectWithinFloatPrecision(framePositionsMm(m, f - 1), positions,
                               "positions of frame " + std::to_string(f));
    expectWithinFloatPrecision(frameNormals(m, f - 1), normals,
                               "normals of frame " + std::to_string(f));
    for (size_t v = 0; v < frame->positions.size(); ++v)
      moved += glm::length(frame->positions[v] - ev->restMesh().mesh.positions[v]) > 0.01f;
  }
  EXPECT_GT(moved, 0u) << "the scene must move the face for the comparison to mean anything";

  // Times are frame / fps; LINEAR by default; fps and range in the asset's extras.
  const tinygltf::AnimationSampler& s = m.animations.at(0).samplers.at(0);
  EXPECT_EQ(s.interpolation, "LINEAR");
  const std::vector<float> times = decodeFloats(m, s.input, 1);
  ASSERT_EQ(times.size(), 6u);
  for (int f = 1; f <= 6; ++f) EXPECT_EQ(times[size_t(f - 1)], float(f / 24.0));
  const tinygltf::Value& meta = m.asset.extras.Get("mimic");
  EXPECT_EQ(meta.Get("fps").GetNumberAsDouble(), 24.0);
  EXPECT_EQ(meta.Get("frame_first").GetNumberAsInt(), 1);
  EXPECT_EQ(meta.Get("frame_last").GetNumberAsInt(), 6);
  EXPECT_EQ(meta.Get("scene_frames").Get(1).GetNumberAsInt(), 6);
  EXPECT_EQ(meta.Get("scene").Get<std::string>(), "shot.mimic");
}

TEST_F(BakeCli, PartialBakeEqualsTheSameFramesOfAFullBake) {
  ASSERT_EQ(bake("full.glb", "").code, 0);  // the scene's range, 1-6
  // Listed out of order: the bake sorts them (glTF times must increase).
  const testing_cli::CliRun r = bake("part.gltf", "--frames 6,4-5 --interpolation step");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("3 frames (4-6 at 24 fps)"));
  expectValid(path("part.gltf"));
  const tinygltf::Model full = load(path("full.glb"));
  const tinygltf::Model part = load(path("part.gltf"));
  ASSERT_EQ(part.meshes.at(0).primitives.at(0).targets.size(), 3u);
  EXPECT_EQ(part.animations.at(0).samplers.at(0).interpolation, "STEP");
  EXPECT_EQ(decodeFloats(part, part.animations[0].samplers[0].input, 1),
            (std::vector<float>{float(4 / 24.0), float(5 / 24.0), float(6 / 24.0)}));
  for (int k = 0; k < 3; ++k) {
    // Bit for bit: the frames do not depend on which frames were baked with them.
    EXPECT_EQ(framePositionsMm(part, k), framePositionsMm(full, k + 3)) << "frame " << k + 4;
    EXPECT_EQ(frameNormals(part, k), frameNormals(full, k + 3)) << "frame " << k + 4;
  }
}

TEST_F(BakeCli, BadScenesExit2WithTheLoadersMessagesAndWriteNothing) {
  std::ofstream(path("bad.mimic"))
      << R"({"format": "mimic-scene", "version": 1, "fps": -3, "frames": [1, 2],
             "channels": [{"target": "action:frontalis_inner_l", "keys": [{"t": "x", "v": 1}]}]})";
  testing_cli::CliRun r = runMimic("bake " + path("bad.mimic") + " --out " + path("o.glb"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bad.mimic: /fps"));
  EXPECT_THAT(r.out, HasSubstr("/channels/0/keys/0/t"));
  EXPECT_FALSE(fs::exists(path("o.glb")));

  std::ofstream(path("target.mimic"))
      << R"({"format": "mimic-scene", "version": 1, "frames": [1, 2],
             "channels": [{"target": "action:no_such_muscle", "keys": [{"t": 0, "v": 1}]}]})";
  r = runMimic("bake " + path("target.mimic") + " --out " + path("o.glb"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no_such_muscle"));
  EXPECT_FALSE(fs::exists(path("o.glb")));

  std::ofstream(path("v9.mimic")) << R"({"format": "mimic-scene", "version": 9})";
  r = runMimic("bake " + path("v9.mimic") + " --out " + path("o.glb"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("v9.mimic"));

  r = runMimic("bake " + path("missing.mimic") + " --out " + path("o.glb"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("missing.mimic"));
  EXPECT_FALSE(fs::exists(path("o.glb")));
}

TEST_F(BakeCli, BadArgumentsGiveClearErrorsAndKeepTheOldFile) {
  ASSERT_TRUE(writeFileAtomically(path("keep.glb"), "old bytes").ok());
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--frames 10-5", 2, "item \"10-5\": the range ends before it starts"},
      {"--frames 1-", 2, "missing the last frame"},
      {"--frames 1-3x0", 2, "the step must be at least 1"},
      {"--frames 0-3", 2, "frame 0 is before the scene's first frame 1"},
      {"--frames 1-1001", 2, "at most 1000"},
      {"--interpolation cubic", 2, "interpolation"},
      {"--tolerance -1", 2, "tolerance"},
  };
  for (const Case& c : cases) {
    const testing_cli::CliRun r = bake("keep.glb", c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(c.message)) << c.args;
  }
  EXPECT_EQ(*readFile(path("keep.glb")), "old bytes");

  testing_cli::CliRun r = bake("face.obj", "");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("face.obj: the output must be .glb or .gltf"));
  r = bake("no_dir/face.glb", "");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("no_dir"));
  EXPECT_EQ(runMimic("bake " + path("shot.mimic")).code, 2);   // --out is required
  EXPECT_EQ(runMimic("bake --out " + path("x.glb")).code, 2);  // SCENE is required
}

}  // namespace
}  // namespace mimic
