// The face commands of the mimic executable: info, export-face, export-wrinkles.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "gltf_test_support.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/mouth_cavity.h"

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
  const MouthCavity cavity = *MouthCavity::create(expected);
  ASSERT_FALSE(cavity.empty());
  const size_t n = expected.mesh.vertexCount();
  for (const char* ext : {"glb", "gltf", "obj", "ply", "off", "stl"}) {
    const std::string file = path(std::string("face.") + ext);
    const testing_cli::CliRun r = runMimic("export-face --out " + file);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find(std::to_string(n + cavity.vertexCount()) + " vertices"), std::string::npos)
        << r.out;
    MeshReadOptions ro;
    Expected<TriMesh> back = readMesh(file, ro);
    ASSERT_TRUE(back.ok()) << ext << ": " << back.error().message;
    // The skin and then the mouth's cavity, which closes the opening: a closed surface.
    EXPECT_EQ(back->triangleCount(), expected.mesh.triangleCount() + cavity.triangles().size())
        << ext;
    if (std::string(ext) != "stl") {  // STL stores triangle corners, not shared vertices
      // The grid's vertices in their order, then the cavity's.
      ASSERT_EQ(back->vertexCount(), n + cavity.vertexCount()) << ext;
      for (size_t v = 0; v < n; v += 101)
        EXPECT_LT(glm::length(back->positions[v] - expected.mesh.positions[v]), 1e-3f) << v;
      for (size_t v = 0; v < cavity.vertexCount(); v += 7)
        EXPECT_LT(glm::length(back->positions[n + v] - cavity.restPositions()[v]), 1e-3f) << v;
      EXPECT_TRUE(std::equal(cavity.triangles().begin(), cavity.triangles().end(),
                             back->triangles.end() - long(cavity.triangles().size())))
          << ext;
    }
  }
}

TEST_F(CliFace, ExportFaceWritesTheMouthAsItsOwnPrimitiveAndMaterial) {
  const MaskMesh expected = *tessellateMask(referenceMask());
  const MouthCavity cavity = *MouthCavity::create(expected);
  ASSERT_FALSE(cavity.empty());
  const std::string file = path("face.glb");
  ASSERT_EQ(runMimic("export-face --out " + file).code, 0);
  const gltf_test::ValidatorRun v = gltf_test::runValidator(file);
  EXPECT_EQ(v.status, 0) << v.output;
  EXPECT_NE(v.output.find("\"numErrors\":0"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("\"numWarnings\":0"), std::string::npos) << v.output;
  tinygltf::Model m;
  std::string err;
  ASSERT_TRUE(gltf_test::loadModel(file, &m, &err)) << err;
  const auto& prims = m.meshes.at(0).primitives;
  ASSERT_EQ(prims.size(), 2u);
  EXPECT_EQ(prims[0].attributes, prims[1].attributes);  // one set of vertices
  // The grid's vertices, then the cavity's.
  EXPECT_EQ(m.accessors.at(size_t(prims[0].attributes.at("POSITION"))).count,
            expected.mesh.vertexCount() + cavity.vertexCount());
  // The skin lacks the mouth's strip; the mouth's primitive is the cavity on the same rim.
  EXPECT_EQ(gltf_test::decodeTriangles(m, prims[0]), expected.mesh.triangles);
  EXPECT_EQ(gltf_test::decodeTriangles(m, prims[1]), cavity.triangles());
  const tinygltf::Material& skin = m.materials.at(size_t(prims[0].material));
  const tinygltf::Material& mouth = m.materials.at(size_t(prims[1].material));
  EXPECT_EQ(skin.name, "skin");
  EXPECT_EQ(mouth.name, "mouth_interior");
  // Dark and rough beside the skin, whatever the exact numbers.
  const auto& mc = mouth.pbrMetallicRoughness.baseColorFactor;
  const auto& sc = skin.pbrMetallicRoughness.baseColorFactor;
  for (int c = 0; c < 3; ++c) EXPECT_LT(mc[size_t(c)], 0.25 * sc[size_t(c)]) << c;
  EXPECT_GE(mouth.pbrMetallicRoughness.roughnessFactor, 0.8);
  // OBJ: the same split as groups.
  ASSERT_EQ(runMimic("export-face --out " + path("face.obj")).code, 0);
  std::ifstream in(path("face.obj"));
  const std::string obj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(obj.find("g skin\nusemtl skin\n"), std::string::npos);
  EXPECT_NE(obj.find("g mouth_interior\nusemtl mouth_interior\n"), std::string::npos);
}

TEST_F(CliFace, InfoDescribesMeshesAndMasks) {
  ASSERT_EQ(runMimic("export-face --out " + path("f.glb")).code, 0);
  testing_cli::CliRun r = runMimic("info " + path("f.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "mesh");
  const MaskMesh mm = *tessellateMask(referenceMask());
  EXPECT_EQ(j["vertices"].get<size_t>(),
            mm.mesh.vertexCount() + MouthCavity::create(mm)->vertexCount());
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
