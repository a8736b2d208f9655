// The transfer panel (viewer_transfer.h) and the viewer's save and undo, which it extends.
#include "mimic/viewer/viewer_transfer.h"

#include <algorithm>
#include <cstdio>

#include <imgui.h>
#include <glm/geometric.hpp>

#include "mimic/util/atomic_file.h"
#include "mimic/viewer/viewer.h"
#include "viewer_files.h"
#include "viewer_ui.h"

namespace mimic {

namespace fs = std::filesystem;

namespace {

constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse |
                                         ImGuiWindowFlags_NoSavedSettings;
const ImVec4 kMissing(1.0f, 0.45f, 0.4f, 1.0f), kPlaced(0.5f, 0.9f, 0.5f, 1.0f),
    kWarning(1.0f, 0.7f, 0.3f, 1.0f);

// Why a result deserves a second look (the report has numbers, these are the thresholds an
// artist should know about; docs/transfer.md has the measured ranges).
std::vector<std::string> warnings(const TransferReport& r) {
  std::vector<std::string> w;
  if (!r.relaxation.converged)
    w.push_back("the relaxation stopped before rest: " + r.relaxation.reason);
  if (r.maxLandmarkResidual > 1.0) w.push_back("a point lies over 1 mm from its landmark");
  if (r.rayFraction < 0.95)
    w.push_back(std::to_string(r.projectedByFallback) +
                " control points were filled in where the ray missed the face");
  if (r.maxWrinkleDistance > 1.0) w.push_back("a wrinkle leaves the surface by over 1 mm");
  return w;
}

void copyPath(char* buffer, size_t size, const fs::path& path) {
  std::snprintf(buffer, size, "%s", path.string().c_str());
}

}  // namespace

// --- the viewer's save and undo -----------------------------------------------------------

// A document recovered from an autosave taken during an unsaved transfer names the face files
// written beside the autosave; they move beside the scene before the autosave is removed.
namespace {
Status adoptAutosavedFace(ViewerDocument& doc, const fs::path& stateDir, const fs::path& path) {
  if (stateDir.empty()) return {};
  const fs::path dir = (stateDir / "autosave").lexically_normal();
  SceneFace face = doc.scene().face;
  const auto inAutosave = [&](const fs::path& p) {
    return !p.empty() && p.parent_path().lexically_normal() == dir;
  };
  if (!inAutosave(face.mask) && !inAutosave(face.mesh) && !inAutosave(face.landmarks)) return {};
  const auto move = [&](fs::path& p, const std::string& suffix) -> Status {
    if (!inAutosave(p)) return {};
    Expected<std::string> bytes = readFile(p);
    if (!bytes) return bytes.error();
    const fs::path target = fs::absolute(besideScene(path, suffix)).lexically_normal();
    if (Status st = writeFileAtomically(target, *bytes); !st) return st;
    p = target;
    return {};
  };
  if (Status st = move(face.mask, ".mask.json"); !st) return st;
  if (Status st = move(face.mesh, ".face.ply"); !st) return st;
  if (Status st = move(face.landmarks, ".landmarks.json"); !st) return st;
  // The rerun state beside the autosave: "<autosave>.mask.json" -> "<autosave>.transfer.json".
  const std::string mask = doc.scene().face.mask.string();
  const std::string suffix = ".mask.json";
  if (mask.size() > suffix.size() &&
      mask.compare(mask.size() - suffix.size(), suffix.size(), suffix) == 0) {
    fs::path state = mask.substr(0, mask.size() - suffix.size()) + ".transfer.json";
    if (std::error_code ec; inAutosave(state) && fs::exists(state, ec))
      if (Status st = move(state, ".transfer.json"); !st) return st;
  }
  return doc.replaceFace(face, doc.mask());
}
}  // namespace

Status Viewer::saveSceneAs(const fs::path& path) {
  const fs::path previous = document_.path();
  Status st = adoptAutosavedFace(document_, files_->stateDir, path);
  if (st) st = transfer_->saveDocument(path);
  if (!st) {
    report(st);
    return st;
  }
  afterSave(previous);
  setStatus("saved " + path.string(), false);
  return {};
}

Status Viewer::saveScene() {
  if (document_.path().empty()) {
    Status st = Error{"the scene has no file yet: use save as"};
    report(st);
    return st;
  }
  return saveSceneAs(document_.path());
}

void Viewer::undo() {
  if (transfer_->placing())
    transfer_->undo();
  else
    document_.undo();
}

void Viewer::redo() {
  if (transfer_->placing())
    transfer_->redo();
  else
    document_.redo();
}

Aabb Viewer::viewBox() const {
  if (transfer_ && transfer_->placing()) return boundingBox(transfer_->session()->face().positions);
  return restBox_;
}

// --- the panel -----------------------------------------------------------------------------

Status TransferPanel::fail(const Status& st) {
  if (!st) viewer_.setStatus(st.error().message, true);
  return st;
}

void TransferPanel::afterLoad(TransferSession session, const std::string& what) {
  session_ = std::move(session);
  documentIsResult_ = false;
  open_ = true;
  selected_.clear();
  selectNextMissing();
  setPlacing(true);
  copyPath(facePath_, sizeof facePath_, session_->facePath());
  viewer_.setStatus(what, false);
}

Status TransferPanel::loadFace(const fs::path& path, const std::string& units) {
  Expected<TransferSession> s = TransferSession::loadFace(path, units);
  if (!s) return fail(s.error());
  std::snprintf(units_, sizeof units_, "%s", units.c_str());
  const std::string what = "loaded face " + path.string() + " (" +
                           std::to_string(s->face().vertexCount()) + " vertices)";
  afterLoad(std::move(*s), what);
  return {};
}

Status TransferPanel::loadScene(const fs::path& scenePath) {
  Expected<TransferSession> s = TransferSession::fromScene(scenePath);
  if (!s) return fail(s.error());
  afterLoad(std::move(*s), "the face and points of " + scenePath.string() +
                               ": move points and rerun from its stored state");
  // The document shows that scene's transfer already when it is the one open.
  documentIsResult_ = fs::absolute(viewer_.document().path()).lexically_normal() ==
                      fs::absolute(scenePath).lexically_normal();
  copyPath(landmarksPath_, sizeof landmarksPath_, session_->landmarksFile());
  return {};
}

Status TransferPanel::loadLandmarks(const fs::path& path) {
  if (!session_) return fail(Error{"load a face mesh before its landmarks"});
  if (Status st = session_->loadLandmarks(path); !st) return fail(st);
  copyPath(landmarksPath_, sizeof landmarksPath_, path);
  viewer_.setStatus(
      "loaded " + std::to_string(session_->placedCount()) + " points from " + path.string(), false);
  selectNextMissing();
  return {};
}

Status TransferPanel::saveLandmarks(const fs::path& path) {
  if (!session_) return fail(Error{"no face loaded: no points to save"});
  if (Status st = session_->saveLandmarks(path); !st) return fail(st);
  viewer_.setStatus(
      "saved " + std::to_string(session_->placedCount()) + " points to " + path.string(), false);
  return {};
}

Status TransferPanel::select(const std::string& id) {
  const std::vector<std::string>& ids = requiredPointIds();
  if (std::find(ids.begin(), ids.end(), id) == ids.end())
    return fail(Error{"unknown characteristic point '" + id + "'"});
  selected_ = id;
  return {};
}

void TransferPanel::selectNextMissing() {
  if (!session_) return;
  // Essential points first: a transfer cannot run without them.
  for (const bool essential : {true, false})
    for (const std::string& id : session_->pointIds())
      if (TransferSession::isEssential(id) == essential && !session_->position(id)) {
        selected_ = id;
        return;
      }
}

void TransferPanel::setPlacing(bool on) {
  const bool was = placing();
  placing_ = on;
  if (placing() && !was) viewer_.frameAll();
}

// The camera the viewport draws with while placing (Viewer::drawViewport with viewBox()).
Camera TransferPanel::viewportCamera() const {
  const Aabb box = boundingBox(session_->face().positions);
  const OrbitCamera& oc = viewer_.camera_;
  const float radius = 0.5f * glm::length(box.size()) + glm::length(oc.target - box.center());
  return oc.toCamera(radius);
}

std::optional<glm::dvec3> TransferPanel::surfaceAt(glm::vec2 windowPixel) const {
  const ViewerLayout& l = viewer_.layout();
  const glm::dvec2 pixel(windowPixel.x - float(l.viewportX), windowPixel.y - float(l.viewportY));
  if (pixel.x < 0 || pixel.y < 0 || pixel.x >= l.viewportWidth || pixel.y >= l.viewportHeight)
    return std::nullopt;
  const std::optional<RayHit> hit =
      pickSurface(session_->bvh(), viewportCamera(), l.viewportWidth, l.viewportHeight, pixel);
  if (!hit) return std::nullopt;
  return hit->point;
}

Status TransferPanel::placeAtScreen(const std::string& id, glm::vec2 windowPixel) {
  if (!session_) return fail(Error{"load a face mesh first"});
  const std::string which = id.empty() ? selected_ : id;
  if (which.empty()) return fail(Error{"select the point to place in the list"});
  const std::optional<glm::dvec3> hit = surfaceAt(windowPixel);
  if (!hit)
    return fail(Error{which + ": the click at (" + std::to_string(int(windowPixel.x)) + ", " +
                      std::to_string(int(windowPixel.y)) + ") missed the face"});
  if (Status st = select(which); !st) return st;
  if (Status st = session_->place(which, *hit); !st) return fail(st);
  viewer_.setStatus("placed " + which, false);
  if (id.empty()) selectNextMissing();
  return {};
}

Status TransferPanel::placeNear(const std::string& id, const glm::dvec3& point) {
  if (!session_) return fail(Error{"load a face mesh first"});
  const SurfacePointQuery q = session_->bvh().closestPoint(point);
  if (Status st = session_->place(id, q.point); !st) return fail(st);
  viewer_.setStatus("placed " + id, false);
  return {};
}

Status TransferPanel::removePoint(const std::string& id) {
  if (!session_) return fail(Error{"load a face mesh first"});
  if (Status st = session_->remove(id); !st) return fail(st);
  selected_ = id;  // the next click places it again
  viewer_.setStatus("removed " + id, false);
  return {};
}

void TransferPanel::click(glm::vec2 windowPixel) {
  (void)placeAtScreen({}, windowPixel);
}

bool TransferPanel::beginDrag(glm::vec2 windowPixel) {
  if (!placing()) return false;
  const ViewerLayout& l = viewer_.layout();
  const Camera cam = viewportCamera();
  const glm::vec2 pixel(windowPixel.x - float(l.viewportX), windowPixel.y - float(l.viewportY));
  float best = kPickRadiusPixels * kPickRadiusPixels;
  std::string grabbed;
  for (const std::string& id : session_->pointIds())
    if (const std::optional<glm::dvec3> p = session_->position(id))
      if (const std::optional<glm::vec3> px =
              projectToPixel(cam, l.viewportWidth, l.viewportHeight, glm::vec3(*p))) {
        const float d2 =
            (px->x - pixel.x) * (px->x - pixel.x) + (px->y - pixel.y) * (px->y - pixel.y);
        if (d2 < best) {
          best = d2;
          grabbed = id;
        }
      }
  if (grabbed.empty()) return false;
  selected_ = grabbed;
  dragging_ = true;
  dragMoved_ = false;
  return true;
}

void TransferPanel::dragTo(glm::vec2 windowPixel) {
  if (!dragging_) return;
  const std::optional<glm::dvec3> hit = surfaceAt(windowPixel);
  if (!hit) return;  // off the face: the point waits where it was
  if (session_->place(selected_, *hit, dragMoved_)) dragMoved_ = true;
}

void TransferPanel::endDrag() {
  if (dragging_ && dragMoved_) viewer_.setStatus("moved " + selected_, false);
  dragging_ = false;
}

bool TransferPanel::undo() {
  return session_ && session_->undo();
}

bool TransferPanel::redo() {
  return session_ && session_->redo();
}

Status TransferPanel::run() {
  if (!session_) return fail(Error{"load a face mesh first"});
  if (const std::vector<std::string> m = session_->missingEssential(); !m.empty()) {
    std::string list;
    for (const std::string& id : m) list += (list.empty() ? "" : ", ") + id;
    return fail(Error{"still to place: " + list});
  }
  const bool rerun = session_->result().has_value();
  Expected<const TransferResult*> r = session_->run();
  if (!r) return fail(r.error());
  ViewerDocument& doc = viewer_.document();
  SceneFace face;
  if (!doc.path().empty()) face.mask = besideScene(doc.path(), ".mask.json");
  face.mesh = session_->facePath();
  face.landmarks = session_->landmarksFile();
  if (Status st = doc.replaceFace(face, (*r)->mask); !st) return fail(st);
  // The view stays where the user placed the points (the transferred face lies on that mesh).
  const OrbitCamera camera = viewer_.camera_;
  const bool placed = viewer_.cameraPlaced_;
  if (Status st = viewer_.rebuildFace(); !st) return fail(st);
  viewer_.camera_ = camera;
  viewer_.cameraPlaced_ = placed;
  pendingSave_ = true;
  documentIsResult_ = true;
  placing_ = false;
  const TransferReport& rep = (*r)->report;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s in %.2f s: max landmark residual %.2f mm, %.1f %% projected by ray "
                "(unsaved: save writes the scene and its files)",
                rerun || rep.restarted ? "rerun" : "transferred", rep.seconds,
                rep.maxLandmarkResidual, 100.0 * rep.rayFraction);
  viewer_.setStatus(line, false);
  return {};
}

Status TransferPanel::saveDocument(const fs::path& path, bool asCopy) {
  ViewerDocument& doc = viewer_.document();
  // An autosave copy keeps an edited mask beside it (maskui).
  if (!pendingSave_) return asCopy ? doc.saveCopy(path) : doc.saveAs(path);
  Expected<SceneFace> face = session_->save(path, doc.scene());
  if (!face) return face.error();
  if (asCopy) return {};
  if (Status st = doc.replaceFace(*face, doc.mask()); !st) return st;
  if (Status st = doc.saveAs(path); !st) return st;
  pendingSave_ = false;
  copyPath(landmarksPath_, sizeof landmarksPath_, face->landmarks);
  return {};
}

void TransferPanel::decorate(RenderScene& scene) const {
  const TriMesh& face = session_->face();
  scene.mesh = &face;
  scene.interiors = {};  // the mouth strip indexes the sprung face, not this one
  scene.lines.clear();
  scene.markers.clear();
  scene.wireframe = false;
  if (documentIsResult_ && viewer_.overlays().wrinkles) {
    const MaskMesh& rest = viewer_.rig_->restMesh();
    for (size_t w = 0; w < rest.wrinkles.size(); ++w) {
      Polyline line;
      for (uint32_t v : rest.wrinkles[w].vertices) line.points.push_back(rest.mesh.positions[v]);
      line.color = paletteColor(w);
      line.widthPixels = 2.5f;
      scene.lines.push_back(std::move(line));
    }
  }
  for (const std::string& id : session_->pointIds())
    if (const std::optional<glm::dvec3> p = session_->position(id)) {
      const bool selected = id == selected_;
      const glm::vec3 colour = selected                           ? glm::vec3(1.0f)
                               : TransferSession::isEssential(id) ? glm::vec3(0.3f, 0.9f, 0.4f)
                                                                  : glm::vec3(0.3f, 0.75f, 1.0f);
      scene.markers.push_back({glm::vec3(*p), colour, selected ? 7.0f : 4.5f, false});
    }
}

void TransferPanel::drawReport() {
  const TransferResult& r = *session_->result();
  const TransferReport& rep = r.report;
  ImGui::Text("%s in %.2f s, %d relaxation steps", rep.restarted ? "Rerun" : "Transfer",
              rep.seconds, rep.relaxation.iterations);
  ImGui::Text("landmarks: max residual %.2f mm", rep.maxLandmarkResidual);
  ImGui::Text("projected by ray %.1f %% (%zu filled)", 100.0 * rep.rayFraction,
              rep.projectedByFallback);
  ImGui::Text("wrinkles to face: mean %.3f, max %.3f mm", rep.meanWrinkleDistance,
              rep.maxWrinkleDistance);
  for (const std::string& w : warnings(rep)) ImGui::TextColored(kWarning, "! %s", w.c_str());
  if (session_->resultIsStale()) ImGui::TextColored(kWarning, "points moved: rerun");
  if (ImGui::TreeNode("Residuals per point")) {
    for (const LandmarkResidual& l : rep.landmarks)
      ImGui::Text("%-16s %6.2f mm", l.id.c_str(), l.distance);
    ImGui::TreePop();
  }
}

void TransferPanel::draw(float x, float y, float width, float height) {
  ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, height), ImGuiCond_Always);
  ImGui::Begin("Transfer", nullptr, kPanelFlags);
  ImGui::TextUnformatted("Face mesh (OBJ, PLY, OFF, STL, glTF)");
  ImGui::SetNextItemWidth(-1.0f);
  ImGui::InputText("##face", facePath_, sizeof facePath_);
  ImGui::SetNextItemWidth(70.0f);
  ImGui::InputText("units##units", units_, sizeof units_);
  ImGui::SameLine();
  if (ImGui::Button("Load face")) (void)loadFace(facePath_, units_);
  const ViewerDocument& doc = viewer_.document();
  if (!doc.path().empty() && !doc.scene().face.landmarks.empty()) {
    ImGui::SameLine();
    if (ImGui::Button("This scene's")) (void)loadScene(doc.path());
  }
  if (!session_) {
    ImGui::TextDisabled("Load the new face, then click on it to place each point.");
    if (ImGui::Button("Close")) open_ = false;
    ImGui::End();
    return;
  }
  ImGui::TextUnformatted("Landmarks file");
  ImGui::SetNextItemWidth(-1.0f);
  ImGui::InputText("##landmarks", landmarksPath_, sizeof landmarksPath_);
  if (ImGui::Button("Load")) (void)loadLandmarks(landmarksPath_);
  ImGui::SameLine();
  if (ImGui::Button("Save")) (void)saveLandmarks(landmarksPath_);
  ImGui::SameLine();
  bool on = placing_;
  if (ImGui::Checkbox("Place points", &on)) setPlacing(on);
  ImGui::Separator();
  const std::vector<std::string> missing = session_->missingEssential();
  ImGui::Text("Points: %zu of %zu placed (* essential)", session_->placedCount(),
              session_->pointIds().size());
  ImGui::BeginChild("##points", ImVec2(0.0f, std::max(120.0f, 0.4f * height)), true);
  for (const std::string& id : session_->pointIds()) {
    const bool placed = session_->position(id).has_value();
    const bool essential = TransferSession::isEssential(id);
    const std::string label = std::string(placed ? "[x] " : "[ ] ") + id + (essential ? " *" : "");
    ImGui::PushStyleColor(ImGuiCol_Text, placed ? kPlaced
                                         : essential
                                             ? kMissing
                                             : ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    if (ImGui::Selectable(label.c_str(), id == selected_)) {
      selected_ = id;
      setPlacing(true);
    }
    ImGui::PopStyleColor();
  }
  ImGui::EndChild();
  if (!selected_.empty() && session_->position(selected_)) {
    if (ImGui::Button("Remove point")) (void)removePoint(selected_);
    ImGui::SameLine();
  }
  if (ImGui::Button(session_->result() ? "Rerun" : "Transfer")) (void)run();
  if (pendingSave_) {
    ImGui::SameLine();
    ImGui::TextColored(kWarning, "unsaved");
  }
  if (!missing.empty()) {
    std::string list;
    for (const std::string& id : missing) list += (list.empty() ? "" : ", ") + id;
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(kMissing, "Still to place: %s", list.c_str());
    ImGui::PopTextWrapPos();
  }
  if (session_->result()) {
    ImGui::Separator();
    drawReport();
  }
  ImGui::Separator();
  if (ImGui::Button("Close")) {
    open_ = false;
    placing_ = false;
  }
  ImGui::End();
}

}  // namespace mimic
