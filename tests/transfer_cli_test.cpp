// `mimic transfer`, `mimic transfer --scene` (rerun), `mimic export-face --scene` and
// `mimic export-wrinkles --scene`, run as a user would (MIMIC_BINARY via popen), on faces made
// in code (tests/transfer_faces.h) and written to files; outputs checked against the library.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "mimic/anim/scene.h"
#include "mimic/geometry/bvh.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/transfer/mask_transfer.h"
#include "transfer_faces.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using testing_cli::CliRun;
using testing_cli::runMimic;
using testing_cli::runMimicSplit;

class TransferCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_transfer_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  void writeFace(const std::string& name, const TriMesh& mesh) {
    ASSERT_TRUE(writeMesh(path(name), mesh).ok());
  }
  void writeText(const std::string& name, const std::string& text) {
    std::ofstream(path(name)) << text;
  }
  void writeLandmarks(const std::string& name, const Landmarks& lm) {
    writeText(name, serializeLandmarks(lm));
  }
  // A ~5,000-vertex stretched, rotated, moved copy of the reference face and its landmarks.
  void writeDefaultInputs() {
    t_ = testing_faces::stretchedRotatedMoved();
    face_ = testing_faces::tessellatedFace(t_, 1);
    writeFace("face.ply", face_);
    writeLandmarks("lm.json", testing_faces::transformedLandmarks(t_));
  }
  std::string transferArgs(const std::string& extra = "") const {
    return "transfer --face " + path("face.ply") + " --landmarks " + path("lm.json") + " --out " +
           path("shot.mimic") + " " + extra;
  }

  fs::path dir_;
  testing_faces::FaceTransform t_;
  TriMesh face_;
};

Json readJson(const std::string& file) {
  std::ifstream in(file);
  return Json::parse(in);
}

TEST_F(TransferCli, WritesASceneWithTheTransferredMaskAndAReport) {
  writeDefaultInputs();
  const CliRun r = runMimic(transferArgs("--report " + path("report.json")));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mask transferred"), std::string::npos) << r.out;
  for (const char* f : {"shot.mimic", "shot.mask.json", "shot.transfer.json", "report.json"})
    EXPECT_TRUE(fs::exists(path(f))) << f;
  EXPECT_FALSE(fs::exists(path("shot.face.ply")));  // millimetres already: the mesh is named

  // The scene names the mask, the mesh and the landmarks, relative to itself.
  Expected<Scene> scene = loadScene(path("shot.mimic"));
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(fs::path(scene->face.mask), fs::path(path("shot.mask.json")));
  EXPECT_EQ(fs::path(scene->face.mesh), fs::path(path("face.ply")));
  EXPECT_EQ(fs::path(scene->face.landmarks), fs::path(path("lm.json")));
  const Json raw = readJson(path("shot.mimic"));
  EXPECT_EQ(raw["face"]["mask"], "shot.mask.json");

  // The mask file is the library's transfer of the same inputs.
  Expected<WrinkleMask> mask = loadMask(path("shot.mask.json"));
  ASSERT_TRUE(mask.ok()) << mask.error().message;
  Expected<TriMesh> face = readMesh(path("face.ply"));
  ASSERT_TRUE(face.ok());
  Expected<TransferResult> lib =
      transferMask(referenceMask(), *face, testing_faces::transformedLandmarks(t_));
  ASSERT_TRUE(lib.ok()) << lib.error().message;
  ASSERT_EQ(mask->grid.points.size(), lib->mask.grid.points.size());
  for (size_t k = 0; k < mask->grid.points.size(); ++k)
    ASSERT_LT(glm::length(mask->grid.points[k] - lib->mask.grid.points[k]), 1e-9) << k;

  // The report.
  const Json rep = readJson(path("report.json"));
  EXPECT_EQ(rep["vertices"].get<size_t>(), face_.vertexCount());
  EXPECT_FALSE(rep["restarted"].get<bool>());
  EXPECT_EQ(rep["landmark_residuals_mm"].size(), requiredPointIds().size());
  EXPECT_NEAR(rep["max_landmark_residual_mm"].get<double>(), lib->report.maxLandmarkResidual, 1e-9);
  EXPECT_LT(rep["max_landmark_residual_mm"].get<double>(), 2.0);
  EXPECT_EQ(rep["projection"]["by_ray"].get<size_t>(), lib->report.projectedByRay);
  EXPECT_EQ(rep["projection"]["by_ray"].get<size_t>() +
                rep["projection"]["by_fallback"].get<size_t>() +
                rep["projection"]["extrapolated"].get<size_t>(),
            mask->grid.points.size());
  EXPECT_LT(rep["wrinkle_distance_mm"]["mean"].get<double>(), 0.5);
  EXPECT_LE(rep["wrinkle_distance_mm"]["mean"].get<double>(),
            rep["wrinkle_distance_mm"]["max"].get<double>());
  EXPECT_LT(rep["spring_energy"]["after"].get<double>(),
            rep["spring_energy"]["before"].get<double>());
  EXPECT_TRUE(rep["relaxation"]["converged"].get<bool>());
  EXPECT_GT(rep["seconds"].get<double>(), 0.0);

  // --json prints the same report on stdout.
  const CliRun js = runMimicSplit(transferArgs("--json"));
  ASSERT_EQ(js.code, 0) << js.err;
  const Json printed = Json::parse(js.out);
  EXPECT_EQ(printed["landmark_residuals_mm"], rep["landmark_residuals_mm"]);
}

TEST_F(TransferCli, ExportFaceAndWrinklesOfTheScene) {
  writeDefaultInputs();
  ASSERT_EQ(runMimic(transferArgs()).code, 0);
  const std::string scene = path("shot.mimic");
  const CliRun f = runMimic("export-face --scene " + scene + " --out " + path("sprung.obj"));
  ASSERT_EQ(f.code, 0) << f.out;
  Expected<WrinkleMask> mask = loadMask(path("shot.mask.json"));
  ASSERT_TRUE(mask.ok());
  const MaskMesh expected = *tessellateMask(*mask);
  Expected<TriMesh> sprung = readMesh(path("sprung.obj"));
  ASSERT_TRUE(sprung.ok()) << sprung.error().message;
  // The grid's vertices in their order, then the mouth cavity's (mask/mouth_cavity.h).
  ASSERT_EQ(sprung->vertexCount(),
            expected.mesh.vertexCount() + MouthCavity::create(expected)->vertexCount());
  for (size_t v = 0; v < expected.mesh.vertexCount(); v += 97)
    EXPECT_LT(glm::length(sprung->positions[v] - expected.mesh.positions[v]), 1e-3f) << v;

  const CliRun w = runMimic("export-wrinkles --scene " + scene + " --out " + path("w.json"));
  ASSERT_EQ(w.code, 0) << w.out;
  const Json j = readJson(path("w.json"));
  ASSERT_EQ(j["wrinkles"].size(), referenceMask().wrinkles.size());
  // Every wrinkle is a polyline on the new face, in its coordinates.
  Expected<TriangleBvh> bvh = TriangleBvh::build(face_);
  ASSERT_TRUE(bvh.ok());
  double worst = 0.0;
  for (const Wrinkle& wr : referenceMask().wrinkles) {
    const Json& line = j["wrinkles"][wr.id];
    ASSERT_GE(line.size(), 2u) << wr.id;
    for (const Json& p : line) {
      const glm::dvec3 x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      worst = std::max(worst, bvh->closestPoint(x).distance);
    }
  }
  EXPECT_LT(worst, 2.0);
  // The forehead line lies above the eyes in the face's own up direction.
  const glm::dvec3 up = glm::normalize(t_.linear * glm::dvec3(0, 1, 0));
  const Json& fh = j["wrinkles"]["forehead_1"][j["wrinkles"]["forehead_1"].size() / 2];
  const Json& eye = j["points"]["eye_inner_l"];
  const glm::dvec3 d(fh[0].get<double>() - eye[0].get<double>(),
                     fh[1].get<double>() - eye[1].get<double>(),
                     fh[2].get<double>() - eye[2].get<double>());
  EXPECT_GT(glm::dot(d, up), 5.0);

  // --scene and --mask together are a usage error; a missing scene is named.
  EXPECT_EQ(runMimic("export-face --scene " + scene + " --mask x.json --out " + path("a.obj")).code,
            2);
  const CliRun missing = runMimic("export-face --scene " + path("nope.mimic") + " --out a.obj");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("nope.mimic"), std::string::npos) << missing.out;
}

TEST_F(TransferCli, RerunFromTheSceneContinuesWhereItStopped) {
  writeDefaultInputs();
  ASSERT_EQ(runMimic(transferArgs()).code, 0);
  const std::string rerun = "transfer --scene " + path("shot.mimic") + " --json";
  // Unchanged landmarks: at rest at once, same mask.
  const WrinkleMask before = *loadMask(path("shot.mask.json"));
  CliRun r = runMimicSplit(rerun);
  ASSERT_EQ(r.code, 0) << r.err;
  Json rep = Json::parse(r.out);
  EXPECT_TRUE(rep["restarted"].get<bool>());
  EXPECT_EQ(rep["relaxation"]["iterations"].get<int>(), 0);
  const WrinkleMask same = *loadMask(path("shot.mask.json"));
  for (size_t k = 0; k < before.grid.points.size(); ++k)
    ASSERT_LT(glm::length(same.grid.points[k] - before.grid.points[k]), 1e-9);

  // The user moves mouth_corner_l 3 mm along the face and reruns: the point follows.
  Landmarks lm = testing_faces::transformedLandmarks(t_);
  const WrinkleMask& ref = referenceMask();
  const glm::dvec2 uv = ref.findPoint("mouth_corner_l")->uv;
  const double step = 3.0 / glm::length(t_.linear * ref.surface().evaluate(uv.x, uv.y).du);
  const glm::dvec3 moved = t_.apply(ref.surface().position(uv.x + step, uv.y));
  for (size_t i = 0; i < lm.size(); ++i)
    if (lm.ids[i] == "mouth_corner_l") lm.positions[i] = moved;
  writeLandmarks("lm.json", lm);
  r = runMimicSplit(rerun);
  ASSERT_EQ(r.code, 0) << r.err;
  rep = Json::parse(r.out);
  EXPECT_GT(rep["relaxation"]["iterations"].get<int>(), 0);
  const WrinkleMask after = *loadMask(path("shot.mask.json"));
  const glm::dvec3 p = pointPosition(after, *after.findPoint("mouth_corner_l"));
  const glm::dvec3 p0 = pointPosition(before, *before.findPoint("mouth_corner_l"));
  EXPECT_LT(glm::length(p - moved), 1.0);
  EXPECT_GT(glm::length(p - p0), 2.0);

  // Without its state file the rerun says what is missing.
  fs::remove(path("shot.transfer.json"));
  r = runMimic("transfer --scene " + path("shot.mimic"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("shot.transfer.json"), std::string::npos) << r.out;
}

TEST_F(TransferCli, FaceInOtherUnitsIsConvertedAndWritten) {
  t_ = testing_faces::stretchedRotatedMoved();
  TriMesh cm = testing_faces::tessellatedFace(t_, 1);
  for (glm::vec3& p : cm.positions) p /= 10.0f;
  writeFace("face.ply", cm);
  Landmarks lm = testing_faces::transformedLandmarks(t_);
  Json j = Json::parse(serializeLandmarks(lm));
  j["units"] = "cm";
  for (auto& [id, p] : j["landmarks"].items())
    for (auto& x : p) x = x.get<double>() / 10.0;
  writeText("lm.json", j.dump());
  const CliRun r = runMimic(transferArgs("--face-units cm"));
  ASSERT_EQ(r.code, 0) << r.out;
  Expected<Scene> scene = loadScene(path("shot.mimic"));
  ASSERT_TRUE(scene.ok());
  EXPECT_EQ(fs::path(scene->face.mesh), fs::path(path("shot.face.ply")));
  Expected<TriMesh> mm = readMesh(path("shot.face.ply"));
  ASSERT_TRUE(mm.ok());
  EXPECT_NEAR(mm->positions[7].x, 10.0f * cm.positions[7].x, 1e-3f);
  EXPECT_EQ(runMimic(transferArgs("--face-units inch")).code, 2);
}

// Bad input: one line naming what is wrong, exit 1, and nothing written.
class TransferCliBadInput : public TransferCli {
 protected:
  void expectFailure(const std::string& args, const std::string& needle) {
    const CliRun r = runMimicSplit(args);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("mimic transfer: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(path("shot.mimic")));
    EXPECT_FALSE(fs::exists(path("shot.mask.json")));
  }
};

TEST_F(TransferCliBadInput, LandmarkIds) {
  writeDefaultInputs();
  Json j = Json::parse(serializeLandmarks(testing_faces::transformedLandmarks(t_)));
  j["landmarks"]["nose_top"] = j["landmarks"]["nose_tip"];
  writeText("lm.json", j.dump());
  expectFailure(transferArgs(),
                "/landmarks/nose_top: unknown landmark id \"nose_top\" (did you "
                "mean \"nose_tip\"?)");
  j["landmarks"].erase("nose_top");
  j["landmarks"].erase("chin");
  j["landmarks"].erase("eye_outer_r");
  writeText("lm.json", j.dump());
  expectFailure(transferArgs(), "missing required landmarks: ");
  const CliRun r = runMimicSplit(transferArgs());
  EXPECT_NE(r.err.find("chin"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("eye_outer_r"), std::string::npos) << r.err;
}

TEST_F(TransferCliBadInput, LandmarksOffTheSurfaceOrDegenerate) {
  writeDefaultInputs();
  Landmarks lm = testing_faces::transformedLandmarks(t_);
  for (size_t i = 0; i < lm.size(); ++i)
    if (lm.ids[i] == "chin") lm.positions[i] += 30.0 * glm::normalize(t_.linear[2]);
  writeLandmarks("lm.json", lm);
  expectFailure(transferArgs(), "/landmarks/chin: is 29.2 mm from the face surface");
  // All on one line (the face's up through the nose tip).
  lm = testing_faces::transformedLandmarks(t_);
  for (size_t i = 0; i < lm.size(); ++i)
    lm.positions[i] = lm.positions[0] + double(i) * 5.0 * glm::normalize(t_.linear[1]);
  writeLandmarks("lm.json", lm);
  expectFailure(transferArgs(), "degenerate: all landmarks lie nearly on one line");
  // Left and right swapped.
  lm = testing_faces::transformedLandmarks(t_);
  for (std::string& id : lm.ids)
    if (id.size() > 2 && id[id.size() - 2] == '_') id.back() = id.back() == 'l' ? 'r' : 'l';
  writeLandmarks("lm.json", lm);
  expectFailure(transferArgs(), "left and right are swapped");
}

TEST_F(TransferCliBadInput, MeshesThatAreNotFaces) {
  // A plane and a head-sized ball with the reference landmarks moved onto them.
  writeFace("face.ply", testing_faces::planeMesh(90.0));
  writeLandmarks("lm.json", testing_faces::landmarksOnPlane(90.0));
  expectFailure(transferArgs(), "not a face");
  const glm::dvec3 centre(0.0, -20.0, 40.0);
  writeFace("face.ply", testing_faces::sphereMesh(centre, 80.0));
  writeLandmarks("lm.json", testing_faces::landmarksOnSphere(centre, 80.0));
  expectFailure(transferArgs(), "not a face: nose_tip stands ");
  // A 200 mm box around the reference face, landmarks where they are: far from its sides.
  TriMesh box;
  for (int k = 0; k < 8; ++k)
    box.positions.emplace_back(k & 1 ? 100 : -100, k & 2 ? 100 : -100, k & 4 ? 150 : -50);
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  writeFace("face.ply", box);
  writeLandmarks("lm.json", testing_faces::transformedLandmarks({}));
  expectFailure(transferArgs(), "mm from the face surface (at most 10.0 mm allowed)");
  // And landmarks pressed onto its front side.
  writeLandmarks("lm.json", testing_faces::landmarksOnPlane(150.0));
  expectFailure(transferArgs(), "not a face");
}

TEST_F(TransferCliBadInput, FilesAndUsage) {
  writeDefaultInputs();
  const CliRun none = runMimicSplit("transfer --face " + path("nope.obj") + " --landmarks " +
                                    path("lm.json") + " --out " + path("shot.mimic"));
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("nope.obj"), std::string::npos) << none.err;
  writeText("lm.json", "{\"landmarks\": [1, 2]");
  expectFailure(transferArgs(), "lm.json");
  EXPECT_EQ(runMimic("transfer").code, 2);
  EXPECT_EQ(runMimic("transfer --face " + path("face.ply")).code, 2);
  EXPECT_EQ(runMimic("transfer --scene a.mimic --face " + path("face.ply")).code, 2);
  // A scene that no transfer wrote.
  ASSERT_TRUE(saveScene(path("plain.mimic"), Scene{}).ok());
  const CliRun plain = runMimicSplit("transfer --scene " + path("plain.mimic"));
  EXPECT_EQ(plain.code, 1);
  EXPECT_NE(plain.err.find("needs mask, mesh and landmarks"), std::string::npos) << plain.err;
}

}  // namespace
}  // namespace mimic
