#pragma once
// The viewer's transfer panel (issue 7; paper section 3.2): load a face mesh, place each
// characteristic point by clicking on its surface (the list shows which are placed and which
// essential ones are still to place), run the transfer (cylinder fit, relaxation, projection),
// move points and rerun from the stored state, and save the scene with its files as
// `mimic transfer` does. The model is a TransferSession (transfer_session.h); this is its UI.
//
// Contract. While placing is on, the viewport shows the loaded face, the placed points (the
// selected one larger, white) and the last result's wrinkles over it, and a left click on the
// surface places the selected point there (a screen ray against the face's BVH), then selects
// the next point still to place. Undo/redo (Edit menu, Ctrl+Z) undo placements while placing is
// on. A successful run makes the result the document's face (ViewerDocument::replaceFace: the
// tessellated transferred mask, posable with the action sliders) and turns placing off; the
// document then has an unsaved transfer, and the next save (any of File > Save, Save as,
// the quit prompt, a script's save) writes SCENE.mask.json, SCENE.transfer.json, the face in mm
// (SCENE.face.ply, unless its file is in mm) and SCENE.landmarks.json (unless the points came
// unedited from a file) before the scene, all atomically. Every error (a bad mesh or unit,
// missing or degenerate points, swapped sides, not a face, a ray that misses) goes to the
// status line and changes nothing.

#include <filesystem>
#include <optional>
#include <string>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/render/render_scene.h"
#include "mimic/viewer/transfer_session.h"

namespace mimic {

class Viewer;

class TransferPanel {
 public:
  explicit TransferPanel(Viewer& viewer) : viewer_(viewer) {}

  // The panel replaces the Actions panel while open.
  bool isOpen() const { return open_; }
  void setOpen(bool open) { open_ = open; }

  // Each reports to the viewer's status line too.
  Status loadFace(const std::filesystem::path& path, const std::string& units = "mm");
  // The face of a scene written by a transfer, to move points and rerun from its stored state.
  Status loadScene(const std::filesystem::path& scenePath);
  Status loadLandmarks(const std::filesystem::path& path);
  Status saveLandmarks(const std::filesystem::path& path);
  Status select(const std::string& id);
  const std::string& selected() const { return selected_; }
  // Places the selected point (or `id`) where the viewport's pixel (window coordinates) sees
  // the face; an Error when the ray misses it.
  Status placeAtScreen(const std::string& id, glm::vec2 windowPixel);
  // Places `id` at the point of the face's surface closest to `point` (mm).
  Status placeNear(const std::string& id, const glm::dvec3& point);
  Status removePoint(const std::string& id);
  Status run();
  bool undo();
  bool redo();

  bool placing() const { return placing_ && session_.has_value(); }
  void setPlacing(bool on);
  const std::optional<TransferSession>& session() const { return session_; }
  // A result applied to the document and not yet written.
  bool pendingSave() const { return pendingSave_; }
  // Writes the document to `path`: with a pending transfer, its files too (see above); `asCopy`
  // leaves the document's path and saved state alone (the autosave).
  Status saveDocument(const std::filesystem::path& path, bool asCopy = false);

  // Viewer hooks: the panel (in the left slot), a click in the viewport, the viewport's content.
  void draw(float x, float y, float width, float height);
  void click(glm::vec2 windowPixel);
  // A left press within the pick radius of a placed point grabs it (and selects it): true when
  // one was grabbed. Moves place it where the ray meets the face (misses are skipped); the
  // whole drag is one undo entry.
  bool beginDrag(glm::vec2 windowPixel);
  void dragTo(glm::vec2 windowPixel);
  void endDrag();
  bool dragging() const { return dragging_; }
  void decorate(RenderScene& scene) const;

 private:
  Status fail(const Status& st);
  void afterLoad(TransferSession session, const std::string& what);
  void selectNextMissing();
  void drawReport();
  Camera viewportCamera() const;
  std::optional<glm::dvec3> surfaceAt(glm::vec2 windowPixel) const;

  Viewer& viewer_;
  bool open_ = false, placing_ = false, pendingSave_ = false;
  bool dragging_ = false, dragMoved_ = false;
  std::optional<TransferSession> session_;
  bool documentIsResult_ = false;  // the document's face is this session's transfer
  std::string selected_;
  char facePath_[1024] = {}, units_[32] = "mm", landmarksPath_[1024] = {};
};

}  // namespace mimic
