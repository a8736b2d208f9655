// The viewer's transfer panel on the offscreen viewer (EGL, as `mimic view --script` runs it):
// points placed by screen position land where the ray meets the face, the transfer from the
// viewer is the library's and the CLI's, a moved point and a rerun move the result, errors go
// to the status line, and the saved scene is accepted by `mimic scene check` and reloads.
#include "mimic/viewer/viewer_transfer.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "cli_helpers.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"
#include "mimic/viewer/autosave.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "transfer_faces.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using testing_cli::runMimic;

constexpr int kWidth = 800, kHeight = 560;

class ViewerTransfer : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("viewer_transfer_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    t_ = testing_faces::stretchedRotatedMoved();
    ASSERT_TRUE(writeMesh(dir_ / "face.ply", testing_faces::tessellatedFace(t_, 1)).ok());
    Expected<TriMesh> face = readTransferFace(dir_ / "face.ply", 1.0);
    ASSERT_TRUE(face.ok());
    face_ = std::move(*face);
    landmarks_ = testing_faces::transformedLandmarks(t_);
    std::ofstream(dir_ / "lm.json") << serializeLandmarks(landmarks_);
    Expected<ViewerDocument> doc = ViewerDocument::create(Scene{}, referenceMask());
    ASSERT_TRUE(doc.ok());
    ViewerOptions options;
    options.samples = 1;
    options.configDirectory = dir_ / "config";
    options.stateDirectory = dir_ / "state";
    options_ = options;
    Expected<std::unique_ptr<OffscreenViewer>> host =
        OffscreenViewer::create(std::move(*doc), kWidth, kHeight, options);
    if (!host) GTEST_SKIP() << "no EGL: " << host.error().message;
    host_ = std::move(*host);
    ASSERT_TRUE(host_->frame(0.0).ok());
  }
  void TearDown() override {
    host_.reset();
    fs::remove_all(dir_);
  }
  Viewer& viewer() { return host_->viewer(); }
  TransferPanel& panel() { return viewer().transferPanel(); }
  ScriptSummary script(const std::string& text) {
    Expected<Script> s = parseScript(text, "test.script");
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
    if (!s) return {false, true, s.error().message};
    return runScript(*s, *host_);
  }
  // Where the viewport shows `p`, in window pixels (the camera the panel picks with).
  std::optional<glm::vec2> windowPixelOf(const glm::dvec3& p) {
    const Aabb box = boundingBox(panel().session()->face().positions);
    const OrbitCamera& oc = viewer().camera();
    const float radius = 0.5f * glm::length(box.size()) + glm::length(oc.target - box.center());
    const ViewerLayout& l = viewer().layout();
    const std::optional<glm::vec3> px =
        projectToPixel(oc.toCamera(radius), l.viewportWidth, l.viewportHeight, glm::vec3(p));
    if (!px) return std::nullopt;
    return glm::vec2(px->x + float(l.viewportX), px->y + float(l.viewportY));
  }

  fs::path dir_;
  testing_faces::FaceTransform t_;
  TriMesh face_;
  Landmarks landmarks_;
  std::unique_ptr<OffscreenViewer> host_;
  ViewerOptions options_;
};

TEST_F(ViewerTransfer, APointPlacedOnScreenLandsWhereTheRayMeetsTheFace) {
  ASSERT_TRUE(panel().loadFace(dir_ / "face.ply").ok()) << viewer().status();
  ASSERT_TRUE(panel().placing());
  // Look at the face from its own front (the face is turned), then frame it.
  const glm::dvec3 front = glm::normalize(t_.linear * glm::dvec3(0, 0, 1));
  viewer().camera().yawDegrees = float(glm::degrees(std::atan2(front.x, front.z)));
  viewer().camera().pitchDegrees = float(glm::degrees(std::asin(front.y)));
  viewer().frameAll();
  ASSERT_TRUE(host_->frame(0.0).ok());
  for (const char* id : {"nose_tip", "chin", "eye_outer_l", "mouth_corner_r"}) {
    // The landmark pressed onto the tessellated surface (the landmarks lie on the mask's spline).
    const glm::dvec3 target = panel().session()->bvh().closestPoint(*landmarks_.find(id)).point;
    const std::optional<glm::vec2> pixel = windowPixelOf(target);
    ASSERT_TRUE(pixel);
    ASSERT_TRUE(panel().placeAtScreen(id, *pixel).ok()) << id << ": " << viewer().status();
    const glm::dvec3 placed = *panel().session()->position(id);
    // On the surface, where the pixel sees it (the point is visible from the front).
    EXPECT_LT(panel().session()->bvh().closestPoint(placed).distance, 1e-3) << id;
    EXPECT_LT(glm::length(placed - target), 0.02) << id;
  }
  // A click in the background misses: the status says so and nothing moves.
  const size_t before = panel().session()->placedCount();
  const ViewerLayout& l = viewer().layout();
  EXPECT_FALSE(
      panel().placeAtScreen("nasion", {float(l.viewportX + 2), float(l.viewportY + 2)}).ok());
  EXPECT_TRUE(viewer().statusIsError());
  EXPECT_NE(viewer().status().find("missed"), std::string::npos) << viewer().status();
  EXPECT_EQ(panel().session()->placedCount(), before);
  // Placements undo through the viewer's undo while placing; the document's history is untouched.
  EXPECT_TRUE(script("undo").ok);
  EXPECT_FALSE(panel().session()->position("mouth_corner_r"));
  EXPECT_TRUE(script("redo").ok);
  EXPECT_TRUE(panel().session()->position("mouth_corner_r"));
  EXPECT_FALSE(viewer().document().canUndo());

  // Through a real click in the viewport (ImGui input, as a hand would).
  ASSERT_TRUE(panel().select("nasion").ok());
  const glm::dvec3 nasion = panel().session()->bvh().closestPoint(*landmarks_.find("nasion")).point;
  const std::optional<glm::vec2> pixel = windowPixelOf(nasion);
  ASSERT_TRUE(pixel);
  // ImGui floors the mouse position: click on a whole pixel.
  const glm::vec2 whole = glm::floor(*pixel);
  ASSERT_TRUE(script("click " + std::to_string(whole.x) + " " + std::to_string(whole.y)).ok);
  ASSERT_TRUE(panel().session()->position("nasion"));
  const glm::dvec3 clicked = *panel().session()->position("nasion");
  const std::optional<glm::vec2> back = windowPixelOf(clicked);
  ASSERT_TRUE(back);
  EXPECT_LT(glm::length(*back - whole), 0.02f);
  EXPECT_LT(panel().session()->bvh().closestPoint(clicked).distance, 1e-3);
  EXPECT_LT(glm::length(clicked - nasion), 2.0);  // within a pixel or so of the landmark

  // A drag from a placed point moves it over the surface; one undo puts it back.
  const glm::dvec3 tip = *panel().session()->position("nose_tip");
  const glm::vec2 from = glm::floor(*windowPixelOf(tip));
  const glm::vec2 to = from + glm::vec2(12.0f, 20.0f);
  ASSERT_TRUE(script("drag " + std::to_string(from.x) + " " + std::to_string(from.y) + " " +
                     std::to_string(to.x) + " " + std::to_string(to.y))
                  .ok);
  EXPECT_EQ(panel().selected(), "nose_tip");
  const glm::dvec3 dragged = *panel().session()->position("nose_tip");
  EXPECT_LT(glm::length(*windowPixelOf(dragged) - to), 0.02f);
  EXPECT_LT(panel().session()->bvh().closestPoint(dragged).distance, 1e-3);
  EXPECT_GT(glm::length(dragged - tip), 3.0);
  EXPECT_TRUE(script("undo").ok);
  EXPECT_EQ(*panel().session()->position("nose_tip"), tip);
}

TEST_F(ViewerTransfer, TheViewersTransferIsTheLibrarysAndTheCli) {
  const ScriptSummary s =
      script("transfer-panel on\nface " + (dir_ / "face.ply").string() + "\nlandmarks load " +
             (dir_ / "lm.json").string() + "\ntransfer\n");
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_FALSE(viewer().statusIsError()) << viewer().status();
  Expected<TransferResult> lib = transferMask(referenceMask(), face_, landmarks_);
  ASSERT_TRUE(lib.ok());
  // The document's face is the result: the same mask, posable.
  EXPECT_EQ(serializeMask(viewer().document().mask()), serializeMask(lib->mask));
  EXPECT_FALSE(panel().placing());
  EXPECT_TRUE(viewer().document().isDirty());
  const std::vector<glm::vec3> rest = viewer().displayedMesh().positions;
  ASSERT_TRUE(script("preset surprise\nsettle").ok);
  double moved = 0.0;
  for (size_t i = 0; i < rest.size(); ++i)
    moved = std::max(moved, double(glm::length(viewer().displayedMesh().positions[i] - rest[i])));
  EXPECT_GT(moved, 1.0);

  const testing_cli::CliRun cli =
      runMimic("transfer --face " + (dir_ / "face.ply").string() + " --landmarks " +
               (dir_ / "lm.json").string() + " --out " + (dir_ / "cli.mimic").string());
  ASSERT_EQ(cli.code, 0) << cli.out;
  Expected<std::string> cliMask = readFile(dir_ / "cli.mask.json");
  ASSERT_TRUE(cliMask.ok());
  EXPECT_EQ(*cliMask, serializeMask(viewer().document().mask()));

  // Saved: the scene and its files, accepted by scene check, reloading the same face.
  ASSERT_TRUE(script("save " + (dir_ / "shot.mimic").string()).ok);
  EXPECT_FALSE(viewer().document().isDirty());
  EXPECT_FALSE(panel().pendingSave());
  for (const char* f : {"shot.mimic", "shot.mask.json", "shot.transfer.json"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "shot.face.ply"));        // the mesh was in mm: named as is
  EXPECT_FALSE(fs::exists(dir_ / "shot.landmarks.json"));  // unedited: the file it came from
  const testing_cli::CliRun check = runMimic("scene check " + (dir_ / "shot.mimic").string());
  EXPECT_EQ(check.code, 0) << check.out;
  Expected<ViewerDocument> reopened = ViewerDocument::open(dir_ / "shot.mimic");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(serializeMask(reopened->mask()), serializeMask(lib->mask));
  EXPECT_EQ(reopened->scene().face.mesh, fs::absolute(dir_ / "face.ply").lexically_normal());
  EXPECT_EQ(reopened->scene(), viewer().document().scene());
}

TEST_F(ViewerTransfer, AMovedPointAndARerunMoveTheResultAndErrorsGoToTheStatusLine) {
  ASSERT_TRUE(panel().loadFace(dir_ / "face.ply").ok());
  // Nothing placed: the transfer says what is missing, the document keeps its face.
  EXPECT_FALSE(panel().run().ok());
  EXPECT_NE(viewer().status().find("still to place"), std::string::npos) << viewer().status();
  ASSERT_TRUE(panel().loadLandmarks(dir_ / "lm.json").ok());
  ASSERT_TRUE(panel().run().ok()) << viewer().status();
  const WrinkleMask first = viewer().document().mask();
  // Move the left mouth corner 4 mm toward the subject's left (the face's own +X) and rerun.
  const glm::dvec3 left = glm::normalize(t_.linear * glm::dvec3(1, 0, 0));
  const glm::dvec3 corner = *landmarks_.find("mouth_corner_l");
  ASSERT_TRUE(script("placing on\nlandmark mouth_corner_l " +
                     std::to_string(corner.x + 4 * left.x) + " " +
                     std::to_string(corner.y + 4 * left.y) + " " +
                     std::to_string(corner.z + 4 * left.z) + "\ntransfer")
                  .ok);
  ASSERT_FALSE(viewer().statusIsError()) << viewer().status();
  EXPECT_TRUE(panel().session()->result()->report.restarted);
  const WrinkleMask& second = viewer().document().mask();
  const glm::dvec3 a = pointPosition(first, *first.findPoint("mouth_corner_l"));
  const glm::dvec3 b = pointPosition(second, *second.findPoint("mouth_corner_l"));
  EXPECT_NEAR(glm::dot(b - a, left), 4.0, 1.0);
  const glm::dvec3 ar = pointPosition(first, *first.findPoint("mouth_corner_r"));
  const glm::dvec3 br = pointPosition(second, *second.findPoint("mouth_corner_r"));
  EXPECT_LT(glm::length(br - ar), 0.5);  // the other corner stays
  // Swapped sides: refused on the status line, the document keeps the last result.
  const std::string kept = serializeMask(viewer().document().mask());
  const glm::dvec3 l = *panel().session()->position("eye_outer_l");
  const glm::dvec3 r = *panel().session()->position("eye_outer_r");
  const glm::dvec3 ml = *panel().session()->position("mouth_corner_l");
  const glm::dvec3 mr = *panel().session()->position("mouth_corner_r");
  ASSERT_TRUE(panel().placeNear("eye_outer_l", r).ok());
  ASSERT_TRUE(panel().placeNear("eye_outer_r", l).ok());
  ASSERT_TRUE(panel().placeNear("mouth_corner_l", mr).ok());
  ASSERT_TRUE(panel().placeNear("mouth_corner_r", ml).ok());
  EXPECT_FALSE(panel().run().ok());
  EXPECT_TRUE(viewer().statusIsError());
  EXPECT_NE(viewer().status().find("swapped"), std::string::npos) << viewer().status();
  EXPECT_EQ(serializeMask(viewer().document().mask()), kept);
  // A bad mesh: the status line names it; the viewer keeps running and drawing.
  std::ofstream(dir_ / "bad.obj") << "v 0 0 0\nf 1 2 3\n";
  const ScriptSummary s = script("face " + (dir_ / "bad.obj").string() + "\nframes 1");
  EXPECT_TRUE(s.ok) << s.message;
  EXPECT_NE(viewer().status().find("bad.obj"), std::string::npos) << viewer().status();
  EXPECT_TRUE(panel().session().has_value());  // the previous face stays loaded
}

TEST_F(ViewerTransfer, AnUnsavedTransferIsAutosavedRecoveredAndSavedWithItsFiles) {
  ASSERT_TRUE(script("face " + (dir_ / "face.ply").string() + "\nlandmarks load " +
                     (dir_ / "lm.json").string() + "\ntransfer\nautosave")
                  .ok);
  const fs::path autosave = viewer().autosaveFile();
  ASSERT_TRUE(fs::exists(autosave));
  EXPECT_TRUE(fs::exists(besideScene(autosave, ".mask.json")));
  const std::string mask = serializeMask(viewer().document().mask());
  host_.reset();  // a crash before any save

  Expected<ViewerDocument> doc = ViewerDocument::create(Scene{}, referenceMask());
  ASSERT_TRUE(doc.ok());
  Expected<std::unique_ptr<OffscreenViewer>> host =
      OffscreenViewer::create(std::move(*doc), kWidth, kHeight, options_);
  ASSERT_TRUE(host.ok());
  host_ = std::move(*host);
  ASSERT_TRUE(viewer().recoveryOffered());
  ASSERT_TRUE(script("recover yes").ok);
  EXPECT_EQ(serializeMask(viewer().document().mask()), mask);
  // Saved: the face's files move beside the scene before the autosave goes.
  ASSERT_TRUE(script("save " + (dir_ / "kept.mimic").string()).ok) << viewer().status();
  EXPECT_FALSE(fs::exists(autosave));
  EXPECT_FALSE(fs::exists(besideScene(autosave, ".mask.json")));
  const testing_cli::CliRun check = runMimic("scene check " + (dir_ / "kept.mimic").string());
  EXPECT_EQ(check.code, 0) << check.out;
  Expected<ViewerDocument> reopened = ViewerDocument::open(dir_ / "kept.mimic");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(serializeMask(reopened->mask()), mask);
  EXPECT_EQ(reopened->scene().face.mask, dir_ / "kept.mask.json");
  EXPECT_TRUE(fs::exists(dir_ / "kept.transfer.json"));
  // The rerun state came along: `mimic transfer --scene` reruns it at rest.
  const testing_cli::CliRun rerun =
      runMimic("transfer --scene " + (dir_ / "kept.mimic").string() + " --json");
  EXPECT_EQ(rerun.code, 0) << rerun.out;
  EXPECT_NE(rerun.out.find("\"restarted\": true"), std::string::npos) << rerun.out;
}

}  // namespace
}  // namespace mimic
