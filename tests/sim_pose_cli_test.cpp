// `mimic pose` and `mimic actions` as a user runs them.
#include <filesystem>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using testing_cli::runMimic;
using testing_cli::runMimicSplit;
using Json = nlohmann::json;

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("mimic_pose_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// Coarse meshes keep the CLI runs quick; the vertex order is export-face's at the same density.
const std::string kCoarse = " --density 2 --refinement 1";

TEST(PoseCli, ActionsListsAll28WithTheirFacsUnits) {
  const testing_cli::CliRun r = runMimicSplit("actions --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["actions"].size(), 28u);
  bool zyg = false;
  for (const Json& a : j["actions"])
    if (a["id"] == "zygomatic_major_l") {
      zyg = true;
      EXPECT_EQ(a["facs"], "AU12");
      EXPECT_EQ(a["side"], "l");
      EXPECT_EQ(a["type"], "linear");
    }
  EXPECT_TRUE(zyg);
  EXPECT_TRUE(j["expressions"].contains("surprise"));
  const testing_cli::CliRun text = runMimic("actions");
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("jaw_open"), std::string::npos);
}

TEST(PoseCli, PoseWritesThePosedMeshInExportFaceOrder) {
  const fs::path dir = tempDir();
  const fs::path rest = dir / "rest.ply", posed = dir / "smile.ply", report = dir / "smile.json";
  ASSERT_EQ(runMimic("export-face --out " + rest.string() + kCoarse).code, 0);
  const testing_cli::CliRun r =
      runMimic("pose --action zygomatic_major_l=1 --action zygomatic_major_r=1 --out " +
               posed.string() + " --report " + report.string() + kCoarse);
  ASSERT_EQ(r.code, 0) << r.out;
  Expected<TriMesh> a = readMesh(rest), b = readMesh(posed);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->vertexCount(), b->vertexCount());
  EXPECT_EQ(a->triangles, b->triangles);
  std::ifstream in(report);
  const Json j = Json::parse(in);
  EXPECT_TRUE(j["converged"].get<bool>());
  const Json& corner = j["landmark_displacement_mm"]["mouth_corner_l"];
  EXPECT_GT(corner[1].get<double>(), 1.0);  // up
  EXPECT_GT(corner[0].get<double>(), 1.0);  // out, toward the subject's left
  EXPECT_TRUE(j["wrinkle_strain"].contains("nasolabial_l"));
  EXPECT_LT(j["wrinkle_strain"]["nasolabial_l"]["min"].get<double>(), 1.0);
  fs::remove_all(dir);
}

TEST(PoseCli, PresetWithAgeAddsBulges) {
  const fs::path dir = tempDir();
  const fs::path out = dir / "surprise.glb";
  const testing_cli::CliRun r =
      runMimicSplit("pose --preset surprise --age 70 --json --out " + out.string() + kCoarse);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_GT(j["bulges"]["max_depth_mm"].get<double>(), 0.1);
  EXPECT_GT(j["amplitudes"]["frontalis_inner_l"].get<double>(), 0.5);
  // The forehead is compressed across its lines when the brows go up.
  for (const char* line : {"forehead_2", "forehead_3", "forehead_4"})
    EXPECT_LT(j["wrinkle_strain"][line]["min"].get<double>(), 0.98) << line;
  fs::remove_all(dir);
}

TEST(PoseCli, BadArgumentsGiveOneLineAndNoFile) {
  const fs::path dir = tempDir();
  const fs::path out = dir / "x.ply";
  struct Case {
    std::string args, message;
    int code;
  };
  const std::vector<Case> cases = {
      {"--preset grumpy", "grumpy", 2},
      {"--action jaw_wiggle=1", "jaw_wiggle", 2},
      {"--action jaw_open=abc", "not a number", 2},
      {"--action jaw_open=5", "[0, 2]", 2},
      {"--preset surprise --emphasis forehead_9=1", "forehead_9", 2},
      {"", "--preset", 2},
      {"--preset surprise --mask /nonexistent/mask.json", "/nonexistent/mask.json", 1},
  };
  for (const Case& c : cases) {
    const testing_cli::CliRun r = runMimicSplit("pose " + c.args + " --out " + out.string());
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mimic
