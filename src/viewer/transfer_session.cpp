#include "mimic/viewer/transfer_session.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic {

namespace fs = std::filesystem;

ScreenRay pickRay(const Camera& camera, int width, int height, glm::dvec2 pixel) {
  const double aspect = double(width) / double(std::max(height, 1));
  const glm::dmat4 clipFromWorld =
      glm::dmat4(camera.projectionMatrix(float(aspect))) * glm::dmat4(camera.viewMatrix());
  const glm::dmat4 worldFromClip = glm::inverse(clipFromWorld);
  const double x = 2.0 * pixel.x / double(width) - 1.0;
  const double y = 1.0 - 2.0 * pixel.y / double(height);
  const glm::dvec4 nearPoint = worldFromClip * glm::dvec4(x, y, -1.0, 1.0);
  const glm::dvec4 farPoint = worldFromClip * glm::dvec4(x, y, 1.0, 1.0);
  ScreenRay ray;
  ray.origin = glm::dvec3(nearPoint) / nearPoint.w;
  ray.direction = glm::normalize(glm::dvec3(farPoint) / farPoint.w - ray.origin);
  return ray;
}

std::optional<RayHit> pickSurface(const TriangleBvh& bvh, const Camera& camera, int width,
                                  int height, glm::dvec2 pixel) {
  const ScreenRay ray = pickRay(camera, width, height, pixel);
  const double length = double(camera.farPlane) - double(camera.nearPlane);
  return bvh.intersect(ray.origin, ray.direction, 0.0, 2.0 * length);
}

Expected<TransferSession> TransferSession::loadFace(const fs::path& path,
                                                    const std::string& units) {
  Expected<double> scale = parseLengthUnits(units, path.string() + ": units");
  if (!scale) return scale.error();
  Expected<TriMesh> face = readTransferFace(path, *scale);
  if (!face) return face.error();
  Expected<TransferSession> s = fromMesh(std::move(*face), path.string());
  if (!s) return s.error();
  s->facePath_ = fs::absolute(path).lexically_normal();
  s->mmPerUnit_ = *scale;
  return s;
}

Expected<TransferSession> TransferSession::fromScene(const fs::path& scenePath) {
  Expected<Scene> scene = loadScene(scenePath);
  if (!scene) return scene.error();
  const SceneFace& sf = scene->face;
  if (sf.mask.empty() || sf.mesh.empty() || sf.landmarks.empty())
    return Error{scenePath.string() +
                 ": /face: needs mask, mesh and landmarks (a scene written by a transfer)"};
  Expected<StoredTransferState> stored =
      loadTransferState(besideScene(scenePath, ".transfer.json"));
  if (!stored) return stored.error();
  if (!stored->referenceMask.empty())
    return Error{scenePath.string() +
                 ": the transfer started from another mask than the built-in reference (rerun "
                 "it with mimic transfer --scene)"};
  Expected<TransferSession> s = loadFace(sf.mesh, "mm");
  if (!s) return s.error();
  if (Status st = s->loadLandmarks(sf.landmarks); !st) return st.error();
  s->undo_.clear();  // opening is not an edit
  s->stored_ = std::move(stored->state);
  return s;
}

Expected<TransferSession> TransferSession::fromMesh(TriMesh face, std::string name) {
  MeshCheckOptions check;
  check.requireManifold = false;
  check.allowEmpty = true;  // refused below with a clearer message
  if (Status st = checkMesh(face, check); !st) return withContext(st.error(), name);
  if (face.triangles.empty()) return Error{name + ": the mesh has no triangles"};
  Expected<TriangleBvh> bvh = TriangleBvh::build(face);
  if (!bvh) return withContext(bvh.error(), name);
  TransferSession s;
  s.face_ = std::move(face);
  if (s.face_.normals.size() != s.face_.positions.size())
    s.face_.normals = computeVertexNormals(s.face_.positions, s.face_.triangles);
  s.bvh_ = std::move(*bvh);
  s.name_ = std::move(name);
  return s;
}

const std::vector<std::string>& TransferSession::pointIds() const {
  return requiredPointIds();
}

bool TransferSession::isEssential(const std::string& id) {
  const std::vector<std::string>& e = essentialLandmarkIds();
  return std::find(e.begin(), e.end(), id) != e.end();
}

std::optional<glm::dvec3> TransferSession::position(const std::string& id) const {
  const auto it = placed_.find(id);
  if (it == placed_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> TransferSession::missingEssential() const {
  std::vector<std::string> out;
  for (const std::string& id : pointIds())
    if (isEssential(id) && !placed_.count(id)) out.push_back(id);
  return out;
}

Landmarks TransferSession::landmarks() const {
  Landmarks lm;
  lm.source = landmarksFile_.empty() ? name_ + " (placed landmarks)" : landmarksFile_.string();
  for (const std::string& id : pointIds())
    if (const auto it = placed_.find(id); it != placed_.end()) {
      lm.ids.push_back(id);
      lm.positions.push_back(it->second);
    }
  return lm;
}

void TransferSession::commit(Placements next, fs::path file) {
  undo_.push_back({std::move(placed_), std::move(landmarksFile_)});
  redo_.clear();
  placed_ = std::move(next);
  landmarksFile_ = std::move(file);
  ++revision_;
}

Status TransferSession::place(const std::string& id, const glm::dvec3& p, bool continuing) {
  const std::vector<std::string>& ids = pointIds();
  if (std::find(ids.begin(), ids.end(), id) == ids.end())
    return Error{"unknown characteristic point '" + id + "'"};
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    return Error{"characteristic point '" + id + "': position is not finite"};
  if (continuing && !undo_.empty() && placed_.count(id)) {
    placed_[id] = p;
    landmarksFile_.clear();
    redo_.clear();
    ++revision_;
    return {};
  }
  Placements next = placed_;
  next[id] = p;
  commit(std::move(next), {});
  return {};
}

Status TransferSession::remove(const std::string& id) {
  if (!placed_.count(id)) return Error{"characteristic point '" + id + "' is not placed"};
  Placements next = placed_;
  next.erase(id);
  commit(std::move(next), {});
  return {};
}

Status TransferSession::loadLandmarks(const fs::path& path) {
  Expected<Landmarks> lm = mimic::loadLandmarks(path);
  if (!lm) return lm.error();
  Placements next;
  for (size_t i = 0; i < lm->size(); ++i) next[lm->ids[i]] = lm->positions[i];
  commit(std::move(next), fs::absolute(path).lexically_normal());
  return {};
}

bool TransferSession::undo() {
  if (undo_.empty()) return false;
  redo_.push_back({std::move(placed_), std::move(landmarksFile_)});
  placed_ = std::move(undo_.back().placed);
  landmarksFile_ = std::move(undo_.back().file);
  undo_.pop_back();
  ++revision_;
  return true;
}

bool TransferSession::redo() {
  if (redo_.empty()) return false;
  undo_.push_back({std::move(placed_), std::move(landmarksFile_)});
  placed_ = std::move(redo_.back().placed);
  landmarksFile_ = std::move(redo_.back().file);
  redo_.pop_back();
  ++revision_;
  return true;
}

Status TransferSession::saveLandmarks(const fs::path& path) const {
  return writeFileAtomically(path, serializeLandmarks(landmarks()));
}

Expected<const TransferResult*> TransferSession::run(const TransferOptions& options) {
  const Landmarks lm = landmarks();
  if (Status st = checkLandmarks(lm); !st) return st.error();
  const TransferState* previous = result_ ? &result_->state : (stored_ ? &*stored_ : nullptr);
  Expected<TransferResult> r = transferMask(referenceMask(), face_, lm, options, previous);
  if (!r) return r.error();
  result_ = std::move(*r);
  stored_.reset();
  resultRevision_ = revision_;
  return &*result_;
}

Expected<SceneFace> TransferSession::save(const fs::path& scenePath, const Scene& scene) const {
  if (!result_) return Error{scenePath.string() + ": no transfer to save yet (run it first)"};
  if (resultIsStale())
    return Error{scenePath.string() +
                 ": the points moved since the last transfer: rerun it before saving"};
  const StoredTransferState state{result_->state, {}};
  const Landmarks lm = landmarks();
  TransferSceneFiles files;
  files.face = &face_;
  if (mmPerUnit_ == 1.0) files.faceFile = facePath_;
  files.landmarks = &lm;
  files.landmarksFile = landmarksFile_;
  files.mask = &result_->mask;
  files.state = &state;
  return writeTransferScene(scenePath, scene, files);
}

}  // namespace mimic
