#pragma once
// TransferSession: what the viewer's transfer panel edits, with no window and no GL (paper
// section 3.2: "he may move some points over the 3D surface, and rerun the relaxation"). A new
// face mesh (any format the core reads, scaled to mm), a BVH over it for picking, the
// characteristic points placed on it so far (each on the surface, where a screen ray hit it),
// an undo history of the placements, and the last transfer: its mask, report and state.
//
// Contract. loadFace() reads and scales the mesh; a bad file, unit or a mesh without triangles
// is an Error naming it and no session. Placing a point needs an id of the reference mask's
// characteristic points (requiredPointIds()) and a finite position; it is undoable, as are
// removing and loading a landmarks file (which replaces every placement). run() transfers the
// reference mask with the placed points (transferMask): the first run starts from scratch,
// later ones (and the first after fromScene) from the stored state of the last successful run
// (the rerun of `mimic transfer --scene`); an Error (missing essential points, degenerate or
// swapped landmarks, not a face) leaves the last result as it was. save() writes the scene and its
// files (transfer_files.h).
//
// Screen picking (pickRay, pickSurface): pure functions of a render camera and a viewport, in
// the pixel convention of camera.h (origin top left, pixel centres at +0.5).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/anim/scene.h"
#include "mimic/geometry/bvh.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/render/camera.h"
#include "mimic/transfer/landmarks.h"
#include "mimic/transfer/mask_transfer.h"
#include "mimic/transfer/transfer_files.h"
#include "mimic/util/expected.h"

namespace mimic {

struct ScreenRay {
  glm::dvec3 origin{0.0};     // on the near plane, mm
  glm::dvec3 direction{0.0};  // unit, away from the eye
};

// The ray through `pixel` of a width x height viewport seen by `camera`.
ScreenRay pickRay(const Camera& camera, int width, int height, glm::dvec2 pixel);
// Where that ray first meets the surface, nullopt when it misses.
std::optional<RayHit> pickSurface(const TriangleBvh& bvh, const Camera& camera, int width,
                                  int height, glm::dvec2 pixel);

class TransferSession {
 public:
  // `units`: mm, cm, m or mm per unit (transfer_files.h).
  static Expected<TransferSession> loadFace(const std::filesystem::path& path,
                                            const std::string& units);
  // The face of a scene written by a transfer (its mesh, landmarks and S.transfer.json), so
  // that run() reruns from the stored state as `mimic transfer --scene` does.
  static Expected<TransferSession> fromScene(const std::filesystem::path& scenePath);
  // A face already in memory (mm); `name` for messages.
  static Expected<TransferSession> fromMesh(TriMesh face, std::string name);

  const TriMesh& face() const { return face_; }
  const TriangleBvh& bvh() const { return bvh_; }
  const std::filesystem::path& facePath() const { return facePath_; }
  double mmPerUnit() const { return mmPerUnit_; }

  // The points to place: the reference mask's characteristic points, in mask order.
  const std::vector<std::string>& pointIds() const;
  static bool isEssential(const std::string& id);
  std::optional<glm::dvec3> position(const std::string& id) const;
  size_t placedCount() const { return placed_.size(); }
  // Essential points still to place, in pointIds() order.
  std::vector<std::string> missingEssential() const;
  // The placed points as Landmarks (mm, requiredPointIds() order); `source` names them.
  Landmarks landmarks() const;

  // Undoable placement edits. `continuing`: the same drag as the last place() of this id, so
  // one undo entry covers the whole drag.
  Status place(const std::string& id, const glm::dvec3& position, bool continuing = false);
  Status remove(const std::string& id);
  Status loadLandmarks(const std::filesystem::path& path);
  bool undo();
  bool redo();
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  // Bumped on every change of the placements (edits, undo, redo).
  uint64_t revision() const { return revision_; }
  // The file the placements came from, until they are edited (then empty).
  const std::filesystem::path& landmarksFile() const { return landmarksFile_; }
  // Writes the placed points (atomically) in the landmarks format.
  Status saveLandmarks(const std::filesystem::path& path) const;

  // Transfers the built-in reference mask with the placed points.
  Expected<const TransferResult*> run(const TransferOptions& options = {});
  const std::optional<TransferResult>& result() const { return result_; }
  // The placements the last result was computed from differ from the current ones.
  bool resultIsStale() const { return result_ && resultRevision_ != revision_; }

  // Writes SCENE and its files (the face mesh, landmarks, mask, state) with `scene`'s other
  // fields; needs a result. Returns the scene's new face.
  Expected<SceneFace> save(const std::filesystem::path& scenePath, const Scene& scene) const;

 private:
  using Placements = std::map<std::string, glm::dvec3>;
  TransferSession() = default;
  void commit(Placements next, std::filesystem::path file);

  TriMesh face_;
  TriangleBvh bvh_;
  std::filesystem::path facePath_;
  std::string name_;
  double mmPerUnit_ = 1.0;
  Placements placed_;
  std::filesystem::path landmarksFile_;
  struct Snapshot {
    Placements placed;
    std::filesystem::path file;
  };
  std::vector<Snapshot> undo_, redo_;
  uint64_t revision_ = 0, resultRevision_ = 0;
  std::optional<TransferResult> result_;
  std::optional<TransferState> stored_;  // from fromScene, until the first run
};

}  // namespace mimic
