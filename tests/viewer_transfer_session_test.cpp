// The transfer panel's model without GL (transfer_session.h): screen rays, placing points on the
// surface with undo, the transfer against the library's, the rerun from the stored state, and
// the saved scene against `mimic scene check` and `mimic transfer --scene`.
#include "mimic/viewer/transfer_session.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "cli_helpers.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "transfer_faces.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using testing_cli::runMimic;

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("viewer_transfer_session_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Camera frontCamera() {
  Camera c;
  c.eye = {10.0f, 20.0f, 400.0f};
  c.target = {0.0f, 5.0f, 0.0f};
  c.fovYDegrees = 30.0f;
  c.nearPlane = 100.0f;
  c.farPlane = 800.0f;
  return c;
}

double distanceToRay(const ScreenRay& r, const glm::dvec3& p) {
  const glm::dvec3 d = p - r.origin;
  return glm::length(d - glm::dot(d, r.direction) * r.direction);
}

TEST(PickRay, PassesThroughTheWorldPointThatProjectsToThePixel) {
  const Camera cam = frontCamera();
  const int w = 640, h = 400;  // not square: the aspect matters
  for (const glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(40, -30, 20), glm::vec3(-60, 45, -50)}) {
    const std::optional<glm::vec3> px = projectToPixel(cam, w, h, p);
    ASSERT_TRUE(px);
    const ScreenRay ray = pickRay(cam, w, h, glm::dvec2(px->x, px->y));
    EXPECT_NEAR(glm::length(ray.direction), 1.0, 1e-12);
    EXPECT_LT(distanceToRay(ray, glm::dvec3(p)), 1e-3) << p.x << " " << p.y;
    // It starts on the near plane, in front of the eye, and points away from it.
    EXPECT_NEAR(glm::dot(ray.origin - glm::dvec3(cam.eye), glm::dvec3(cam.forward())),
                cam.nearPlane, 1e-3);
    EXPECT_GT(glm::dot(ray.direction, glm::dvec3(cam.forward())), 0.0);
  }
  // The centre pixel looks straight along the view direction.
  const ScreenRay centre = pickRay(cam, w, h, {w / 2.0, h / 2.0});
  EXPECT_NEAR(glm::dot(centre.direction, glm::dvec3(cam.forward())), 1.0, 1e-6);
}

TEST(PickSurface, HitsTheFrontOfTheFaceWhereTheRayMeetsIt) {
  const TriMesh face = testing_faces::tessellatedFace({}, 1);
  Expected<TriangleBvh> bvh = TriangleBvh::build(face);
  ASSERT_TRUE(bvh.ok());
  const Camera cam = frontCamera();
  const int w = 500, h = 500;
  int hits = 0;
  for (int i = 1; i < 10; ++i)
    for (int j = 1; j < 10; ++j) {
      const glm::dvec2 pixel(w * i / 10.0, h * j / 10.0);
      const std::optional<RayHit> hit = pickSurface(*bvh, cam, w, h, pixel);
      if (!hit) continue;
      ++hits;
      // The hit projects back onto the pixel, and nothing of the face is closer along the ray.
      const std::optional<glm::vec3> back = projectToPixel(cam, w, h, glm::vec3(hit->point));
      ASSERT_TRUE(back);
      EXPECT_NEAR(back->x, pixel.x, 0.05);
      EXPECT_NEAR(back->y, pixel.y, 0.05);
      const ScreenRay ray = pickRay(cam, w, h, pixel);
      const std::optional<RayHit> any = bvh->intersect(ray.origin, ray.direction, 0.0, 1e6);
      ASSERT_TRUE(any);
      EXPECT_NEAR(any->t, glm::length(hit->point - ray.origin), 1e-6);
    }
  EXPECT_GT(hits, 20);  // the face fills the middle of the view
  // A pixel in the corner sees past the face.
  EXPECT_FALSE(pickSurface(*bvh, cam, w, h, {1.0, 1.0}));
}

class Session : public ::testing::Test {
 protected:
  void SetUp() override {
    t_ = testing_faces::stretchedRotatedMoved();
    face_ = testing_faces::tessellatedFace(t_, 1);
    landmarks_ = testing_faces::transformedLandmarks(t_);
  }
  TransferSession make() {
    Expected<TransferSession> s = TransferSession::fromMesh(face_, "face");
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
    return std::move(*s);
  }
  void placeAll(TransferSession& s) {
    for (size_t i = 0; i < landmarks_.size(); ++i)
      ASSERT_TRUE(s.place(landmarks_.ids[i], landmarks_.positions[i]).ok());
  }
  testing_faces::FaceTransform t_;
  TriMesh face_;
  Landmarks landmarks_;
};

TEST_F(Session, PlacementsAreUndoableAndListWhatIsMissing) {
  TransferSession s = make();
  EXPECT_EQ(s.missingEssential(), essentialLandmarkIds());
  ASSERT_TRUE(s.place("nose_tip", {1, 2, 3}).ok());
  ASSERT_TRUE(s.place("nose_tip", {4, 5, 6}).ok());  // moved
  EXPECT_EQ(*s.position("nose_tip"), glm::dvec3(4, 5, 6));
  EXPECT_EQ(s.missingEssential().size(), essentialLandmarkIds().size() - 1);
  ASSERT_TRUE(s.undo());
  EXPECT_EQ(*s.position("nose_tip"), glm::dvec3(1, 2, 3));
  ASSERT_TRUE(s.undo());
  EXPECT_FALSE(s.position("nose_tip"));
  EXPECT_FALSE(s.undo());
  ASSERT_TRUE(s.redo());
  EXPECT_EQ(*s.position("nose_tip"), glm::dvec3(1, 2, 3));
  ASSERT_TRUE(s.remove("nose_tip").ok());
  EXPECT_FALSE(s.canRedo());
  EXPECT_FALSE(s.remove("nose_tip").ok());
  EXPECT_FALSE(s.place("no_such_point", {0, 0, 0}).ok());
  EXPECT_FALSE(s.place("chin", {NAN, 0, 0}).ok());
  EXPECT_EQ(s.placedCount(), 0u);
  // A run without the essential points is refused and names one of them.
  Expected<const TransferResult*> r = s.run();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("chin"), std::string::npos) << r.error().message;
}

TEST_F(Session, TransferMatchesTheLibraryAndARerunFollowsAMovedPoint) {
  TransferSession s = make();
  placeAll(s);
  Expected<const TransferResult*> r = s.run();
  ASSERT_TRUE(r.ok()) << r.error().message;
  Expected<TransferResult> lib = transferMask(referenceMask(), face_, landmarks_);
  ASSERT_TRUE(lib.ok());
  EXPECT_EQ(serializeMask((*r)->mask), serializeMask(lib->mask));
  EXPECT_FALSE(s.resultIsStale());

  // Move the nose tip 3 mm along the face's own up (on the face: the transferred nose follows).
  const glm::dvec3 up = glm::normalize(t_.linear * glm::dvec3(0, 1, 0));
  const glm::dvec3 before = pointPosition((*r)->mask, *(*r)->mask.findPoint("nose_tip"));
  ASSERT_TRUE(s.place("nose_tip", *s.position("nose_tip") + 3.0 * up).ok());
  EXPECT_TRUE(s.resultIsStale());
  Expected<const TransferResult*> again = s.run();
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_TRUE((*again)->report.restarted);
  const glm::dvec3 after = pointPosition((*again)->mask, *(*again)->mask.findPoint("nose_tip"));
  EXPECT_NEAR(glm::dot(after - before, up), 3.0, 0.6);
  // The same as the library's rerun from the first result's state.
  Landmarks moved = landmarks_;
  for (size_t i = 0; i < moved.size(); ++i)
    if (moved.ids[i] == "nose_tip") moved.positions[i] += 3.0 * up;
  Expected<TransferResult> libAgain = transferMask(referenceMask(), face_, moved, {}, &lib->state);
  ASSERT_TRUE(libAgain.ok());
  EXPECT_EQ(serializeMask((*again)->mask), serializeMask(libAgain->mask));
}

TEST_F(Session, SwappedSidesAreRefusedAndKeepTheLastResult) {
  TransferSession s = make();
  placeAll(s);
  ASSERT_TRUE(s.run().ok());
  const std::string good = serializeMask(s.result()->mask);
  // Swap the eye corners and mouth corners: the face would be mirrored.
  for (const char* pair : {"eye_outer", "eye_inner", "mouth_corner"}) {
    const std::string l = std::string(pair) + "_l", r = std::string(pair) + "_r";
    const glm::dvec3 pl = *s.position(l), pr = *s.position(r);
    ASSERT_TRUE(s.place(l, pr).ok());
    ASSERT_TRUE(s.place(r, pl).ok());
  }
  Expected<const TransferResult*> r = s.run();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("swap"), std::string::npos) << r.error().message;
  EXPECT_EQ(serializeMask(s.result()->mask), good);
}

TEST_F(Session, BadFacesAreErrors) {
  const fs::path dir = tempDir("bad");
  std::ofstream(dir / "garbage.obj") << "v 1 2\nf 1 2 3\n";
  Expected<TransferSession> bad = TransferSession::loadFace(dir / "garbage.obj", "mm");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("garbage.obj"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(TransferSession::loadFace(dir / "missing.ply", "mm").ok());
  ASSERT_TRUE(writeMesh(dir / "face.ply", face_).ok());
  Expected<TransferSession> units = TransferSession::loadFace(dir / "face.ply", "furlongs");
  ASSERT_FALSE(units.ok());
  EXPECT_NE(units.error().message.find("furlongs"), std::string::npos);
  EXPECT_FALSE(TransferSession::fromMesh(TriMesh{}, "empty").ok());
  fs::remove_all(dir);
}

TEST_F(Session, SavedSceneIsAcceptedAndRerunsFromItsState) {
  const fs::path dir = tempDir("save");
  // The face in cm: the scene gets a mm copy beside it.
  TriMesh cm = face_;
  for (glm::vec3& p : cm.positions) p /= 10.0f;
  ASSERT_TRUE(writeMesh(dir / "face_cm.obj", cm).ok());
  Expected<TransferSession> loaded = TransferSession::loadFace(dir / "face_cm.obj", "cm");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  TransferSession s = std::move(*loaded);
  placeAll(s);
  ASSERT_FALSE(s.save(dir / "shot.mimic", Scene{}).ok());  // nothing to save yet
  ASSERT_TRUE(s.run().ok());
  Scene scene;
  scene.fps = 30.0;
  Expected<SceneFace> face = s.save(dir / "shot.mimic", scene);
  ASSERT_TRUE(face.ok()) << face.error().message;
  for (const char* f : {"shot.mimic", "shot.mask.json", "shot.transfer.json", "shot.face.ply",
                        "shot.landmarks.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const testing_cli::CliRun check = runMimic("scene check " + (dir / "shot.mimic").string());
  EXPECT_EQ(check.code, 0) << check.out;
  Expected<Scene> back = loadScene(dir / "shot.mimic");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->fps, 30.0);
  EXPECT_EQ(back->face, *face);
  Expected<WrinkleMask> mask = loadMask(back->face.mask);
  ASSERT_TRUE(mask.ok());
  EXPECT_EQ(serializeMask(*mask), serializeMask(s.result()->mask));

  // Reopened, the session reruns from the stored state as `mimic transfer --scene` does.
  Expected<TransferSession> reopened = TransferSession::fromScene(dir / "shot.mimic");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(reopened->placedCount(), landmarks_.size());
  Expected<const TransferResult*> rerun = reopened->run();
  ASSERT_TRUE(rerun.ok()) << rerun.error().message;
  EXPECT_TRUE((*rerun)->report.restarted);
  EXPECT_EQ((*rerun)->report.firstPassIterations, 0);  // unchanged points: at rest at once
  const testing_cli::CliRun cli = runMimic("transfer --scene " + (dir / "shot.mimic").string());
  ASSERT_EQ(cli.code, 0) << cli.out;
  Expected<WrinkleMask> cliMask = loadMask(dir / "shot.mask.json");
  ASSERT_TRUE(cliMask.ok());
  EXPECT_EQ(serializeMask(*cliMask), serializeMask((*rerun)->mask));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mimic
