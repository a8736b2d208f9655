// The face commands of the mimic executable: info, export-face, export-wrinkles.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;

using testing_cli::runMimic;

class CliFace : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_cli_face_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CliFace, ExportFaceWritesTheTessellatedMaskInEveryFormat) {
  const MaskMesh expected = *tessellateMask(referenceMask());
  for (const char* ext : {"glb", "gltf", "obj", "ply", "off", "stl"}) {
    const std::string file = path(std::string("face.") + ext);
    const testing_cli::CliRun r = runMimic("export-face --out " + file);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find(std::to_string(expected.mesh.vertexCount()) + " vertices"),
              std::string::npos)
        << r.out;
    MeshReadOptions ro;
    Expected<TriMesh> back = readMesh(file, ro);
    ASSERT_TRUE(back.ok()) << ext << ": " << back.error().message;
    // The skin and then the mouth's strip: a file is a closed surface.
    EXPECT_EQ(back->triangleCount(), expected.mesh.triangleCount() + expected.mouthTriangles.size())
        << ext;
    if (std::string(ext) != "stl") {  // STL stores triangle corners, not shared vertices
      EXPECT_EQ(back->vertexCount(), expected.mesh.vertexCount()) << ext;
    }
  }
}

TEST_F(CliFace, InfoDescribesMeshesAndMasks) {
  ASSERT_EQ(runMimic("export-face --out " + path("f.glb")).code, 0);
  testing_cli::CliRun r = runMimic("info " + path("f.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "mesh");
  EXPECT_EQ(j["vertices"].get<size_t>(), tessellateMask(referenceMask())->mesh.vertexCount());
  EXPECT_GT(j["bounding_box"]["max"][1].get<double>() - j["bounding_box"]["min"][1].get<double>(),
            150.0);  // a face, in millimetres
  r = runMimic("info " + std::string(MIMIC_SOURCE_DIR) + "/data/masks/reference.json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("nasolabial_l"), std::string::npos);
  EXPECT_NE(r.out.find("nose_tip"), std::string::npos);
  r = runMimic("info " + std::string(MIMIC_SOURCE_DIR) + "/data/masks/reference.json --json");
  const auto m = nlohmann::json::parse(r.out);
  EXPECT_EQ(m["wrinkles"].size(), referenceMask().wrinkles.size());
  EXPECT_EQ(m["points"].size(), referenceMask().points.size());
}

TEST_F(CliFace, ExportWrinklesGivesPolylinesOnTheMesh) {
  const testing_cli::CliRun r = runMimic("export-wrinkles --out " + path("w.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(path("w.json"));
  const auto j = nlohmann::json::parse(in);
  const MaskMesh mm = *tessellateMask(referenceMask());
  ASSERT_EQ(j["wrinkles"].size(), mm.wrinkles.size());
  for (const WrinkleVertices& w : mm.wrinkles) {
    const auto& line = j["wrinkles"][w.id];
    ASSERT_EQ(line.size(), w.vertices.size()) << w.id;
    const glm::vec3 p = mm.mesh.positions[w.vertices.front()];
    EXPECT_NEAR(line[0][0].get<float>(), p.x, 1e-4);
    EXPECT_NEAR(line[0][1].get<float>(), p.y, 1e-4);
  }
  EXPECT_EQ(j["points"].size(), referenceMask().points.size());
}

TEST_F(CliFace, BadInputGivesExitCodeAndAMessageNamingTheFile) {
  std::ofstream(path("broken.json")) << "{\"format\": \"mimic-wrinkle-mask\", \"version\": 1, ";
  testing_cli::CliRun r =
      runMimic("export-face --mask " + path("broken.json") + " --out " + path("x.glb"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("broken.json"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("x.glb")));
  r = runMimic("info " + path("missing.obj"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("missing.obj"), std::string::npos);
  r = runMimic("export-face --out " + path("face.xyz"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("face.xyz"), std::string::npos) << r.out;
  r = runMimic("export-face --out " + path("nodir/face.glb"));
  EXPECT_EQ(r.code, 1);
  // Usage errors: exit 2.
  EXPECT_EQ(runMimic("export-face").code, 2);
  EXPECT_EQ(runMimic("export-face --out x.glb --density 0").code, 2);
  EXPECT_EQ(runMimic("no-such-command").code, 2);
  EXPECT_EQ(runMimic("").code, 2);
}

}  // namespace
}  // namespace mimic
