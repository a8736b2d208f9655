#pragma once
// Viewer: the interactive viewer's frame: the Dear ImGui panels (Actions, Face: age, wrinkles
// and overlays, File, Timeline, the status line) over a viewport drawn by SceneRenderer, the
// same shaders as the batch renderer. It knows no window system: a host (a GLFW window, or an
// EGL surfaceless context with a framebuffer object for scripts and tests) makes a GL context
// current, feeds ImGui's IO and the platform backend, and calls frame() once per displayed frame.
//
// It is a thin client: the document (viewer_document.h) holds every edit and its undo; the
// face is a FaceRig advanced in real time under the pose's amplitudes, plus WrinkleBulge::apply
// and area-weighted normals on every displayed frame. Real time: frame(elapsed) advances the
// skin by the real time elapsed, capped at ViewerOptions::maxSimulatedFrame per frame (the rig
// substeps for stability itself); when the cap bites, or the simulation takes longer to compute
// than the time it simulates, the frame-time overlay says the skin is behind.
//
// Two sources of the face. Live: the FaceRig above, under the sliders' pose. Timeline: when the
// playhead moves (scrub, frame step, playback) the face is the scene's frame as FrameEvaluator
// computes it, the same bytes `mimic render` gets for that frame. A slider edit goes back to
// live, the live skin taking over the evaluator's state, so the face moves on from where it is.
// While playing, the playhead advances by whole frames of the scene's fps in real time
// (PlaybackClock; looping over the frame range when loop is on): when a displayed frame takes
// longer than a scene frame, the frames it overran are dropped, their skin still simulated (the
// evaluator warms up over them), and the frame-time overlay counts them; the clock never slows.
//
// Contract: create() and every later call need the same current OpenGL 3.3 core context (the
// one the host made); create() makes the ImGui context and its OpenGL3 renderer, and the
// destructor destroys them (the host shuts its platform backend down first). Errors from the
// UI (a file that does not open or save, an edit refused) go to the status line and the app
// keeps running; frame() returns an Error only when drawing fails.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/anim/frame_evaluator.h"
#include "mimic/bulge/wrinkle_bulge.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/render/scene_renderer.h"
#include "mimic/sim/face_rig.h"
#include "mimic/util/expected.h"
#include "mimic/viewer/curve_editor.h"
#include "mimic/viewer/orbit_camera.h"
#include "mimic/viewer/playback_clock.h"
#include "mimic/viewer/viewer_devices.h"
#include "mimic/viewer/viewer_document.h"
#include "mimic/viewer/viewer_mask.h"

namespace mimic {

class TransferPanel;
class RecentFiles;
struct ViewerFiles;

struct ViewerOptions {
  int samples = 4;                 // viewport multisampling
  double maxSimulatedFrame = 0.1;  // s of skin simulated per displayed frame at most, > 0
  std::optional<std::filesystem::path> shaderDirectory;
  ViewerDeviceOptions devices;  // HID devices, keymap, virtual dial box (viewer_devices.h)
  // Autosave (autosave.h): every this many seconds of real time with unsaved changes; 0: never.
  double autosaveSeconds = 60.0;
  // Where recent.json and the autosaves live; empty: userConfigDirectory(), userStateDirectory().
  std::filesystem::path configDirectory, stateDirectory;
  Status validate() const;
};

struct ViewerOverlays {
  bool wrinkles = true;  // isolines coloured by wrinkle, the selected one highlighted
  bool points = true;    // characteristic points
  bool wireframe = false;
  bool timings = true;    // the frame-time overlay
  bool muscles = false;   // muscle attachments: origin/insertion discs, zone outlines
  bool forces = false;    // the muscles' force vectors at the current amplitudes
  bool cylinder = false;  // the cylinder fitted to the rest face
};

// What the last frame cost (milliseconds of wall time) and how the skin kept up.
struct ViewerFrameStats {
  double elapsed = 0.0;    // real seconds since the previous frame
  double simulated = 0.0;  // skin seconds simulated in this frame
  int substeps = 0;
  double simulationMs = 0.0, bulgeMs = 0.0, normalsMs = 0.0, drawMs = 0.0, uiMs = 0.0;
  bool behind = false;         // this frame simulated less than the time that passed
  double realTimeRatio = 1.0;  // smoothed simulated / elapsed (1 = real time)
  bool unstable = false;       // the solver hit its substep limit
  // Timeline playback since it last started: scene frames the playhead advanced, and how many
  // of them were displayed (the others were dropped to keep real time).
  int playbackAdvanced = 0, playbackShown = 0;
  int playbackStep = 0;  // frames advanced in this displayed frame
};

// The panels' layout in pixels for a window size: the viewport is what the panels leave.
struct ViewerLayout {
  float menuHeight = 0, leftWidth = 0, rightWidth = 0, timelineHeight = 0;
  int viewportX = 0, viewportY = 0, viewportWidth = 0, viewportHeight = 0;  // y from the top
  static ViewerLayout forWindow(int width, int height, float menuHeight);
};

class Viewer {
 public:
  static Expected<std::unique_ptr<Viewer>> create(ViewerDocument document,
                                                  const ViewerOptions& options = {});
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // One frame into `target` (the whole window): panels, input, simulation, drawing.
  Status frame(double elapsedSeconds, const FrameTarget& target);

  ViewerDocument& document() { return document_; }
  const ViewerDocument& document() const { return document_; }
  // Opens a scene in place of the current one; a bad file leaves everything as it was and
  // puts its message on the status line (also returned).
  Status openScene(const std::filesystem::path& path);
  // Simulates the skin to rest under the current pose (what a script's `settle` does).
  SettleSummary settle();

  void setStatus(std::string message, bool error);
  const std::string& status() const { return status_; }
  bool statusIsError() const { return statusError_; }

  ViewerOverlays& overlays() { return overlays_; }
  ViewerDevices& devices() { return *devices_; }
  OrbitCamera& camera() { return camera_; }
  void frameAll();
  // -1: none.
  void selectWrinkle(int index);
  int selectedWrinkle() const { return selectedWrinkle_; }

  // Mask editing (viewer_mask_panel.cpp). Edits go through the document's history; when the
  // mask changes the rig is rebuilt from it at the next frame, keeping the view.
  MaskEditorState& maskEditor() { return maskEditor_; }
  void setMaskEditing(bool on);
  // Selects control point (i, j) of the grid (-1, -1: none); an Error outside the grid.
  Status selectControlPoint(int i, int j);
  // Moves a control point to `to` (mm), or so that it projects to window pixel (x, y) (in the
  // plane through it parallel to the screen): one undo entry.
  Status moveControlPoint(int i, int j, const glm::dvec3& to);
  Status dragControlPointTo(int i, int j, float x, float y);
  // What a click at window pixel (x, y) would select (control points only while editing).
  MaskPick pickAt(float x, float y) const;
  Camera viewportCamera() const;
  // The cylinder fitted to the rest face (fitted once per mask revision); empty when the fit
  // failed (the status line says why).
  const std::optional<CylinderFitSummary>& fittedCylinder();

  // The channel the curve editor shows, and a selection of its keys (an Error for a key it
  // does not have).
  void showChannel(const ChannelTarget& target);
  Status selectKeys(const KeySelection& keys);
  // The curve editor (several channels, selection, clipboard, its edits) and its geometry as
  // last drawn (pixels <-> time and value).
  CurveEditor& curveEditor();
  const CurveView& curveView() const;

  void setPlaying(bool playing);
  bool playing() const { return playing_; }
  void setLoop(bool loop) { loop_ = loop; }
  bool loop() const { return loop_; }
  void stepFrame(int delta);

  // True while the face shows the scene's frame (FrameEvaluator), false for the live pose.
  bool showingTimeline() const { return timelineMode_; }

  // The mesh the last frame showed (skin + bulges, normals), mesh order of the sprung mesh.
  const TriMesh& displayedMesh() const { return mesh_; }
  const ViewerFrameStats& stats() const { return stats_; }
  const ViewerLayout& layout() const { return layout_; }

  // Quit asked (window close, File > Quit): with unsaved changes a prompt asks first.
  void requestQuit();
  bool shouldQuit() const { return quit_; }

  // Saves the document (File > Save / Save as): the scene, and with a transfer not yet written
  // its files too (viewer_transfer.h). The status line says what happened.
  Status saveSceneAs(const std::filesystem::path& path);
  Status saveScene();
  TransferPanel& transferPanel() { return *transfer_; }

  // File > Open Recent (recent_files.h) and the autosave (autosave.h).
  const RecentFiles& recentFiles() const;
  Status openRecent(size_t index);
  // Writes the autosave now when there are unsaved changes not autosaved yet; false when there
  // was nothing to write.
  Expected<bool> autosaveNow();
  std::filesystem::path autosaveFile() const;
  // An autosave newer than the open scene waits for an answer (the recovery prompt).
  bool recoveryOffered() const;
  // Accept: the autosaved scene becomes the document (dirty, with the scene's path); decline:
  // the autosave is removed.
  Status recover(bool accept);

 private:
  friend class TransferPanel;
  struct Ui;
  explicit Viewer(ViewerDocument document);
  // keepView: after a mask edit (camera, selection and face source stay).
  Status rebuildFace(bool keepView = false);
  // Makes `doc` the open document and builds its face; on any error keeps the current document,
  // and puts the error on the status line (a face that cannot be built is named by `source`).
  Status adoptDocument(Expected<ViewerDocument> doc, const std::string& source);
  void simulate(double elapsed);
  void goLive();
  Status showTimelineFrame();
  void updateMesh();
  Status drawViewport(const FrameTarget& target);
  void handleViewportInput();
  void pickWrinkle(float x, float y);
  void advancePlayback(double elapsed);
  void drawMenu();
  void drawActionsPanel();
  void drawFacePanel();
  void drawTimelinePanel();
  void drawCurveEditor(float width, float height);
  void drawStatusLine();
  void drawTimingsOverlay();
  void drawPopups();
  void handleShortcuts();
  void report(const Status& st);
  void drawMaskPanel();
  float maskPanelHeight() const;
  void addMaskOverlays(RenderScene& scene);
  bool handleMaskDrag(bool pressInside);
  void syncMaskRig();
  std::vector<ControlHandle> visibleHandles() const;  // where they are drawn (Posed display)
  glm::vec3 poseDisplacementOfControl(int i, int j) const;
  void initFiles();
  void afterOpen();
  void afterSave(const std::filesystem::path& previousPath);
  void tickAutosave(double elapsed);
  void drawRecentMenu();
  void drawRecoveryPopup();
  // What the camera frames and clips to: the transfer panel's face while placing points.
  Aabb viewBox() const;
  void undo();
  void redo();

  ViewerDocument document_;
  ViewerOptions options_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::optional<FaceRig> rig_;
  std::optional<MouthCavity> cavity_;  // the mouth's interior, behind the lips
  std::optional<WrinkleBulge> bulge_;
  TriMesh mesh_;
  std::vector<double> lastBulgeDepth_;  // mm per wrinkle, from the last bulge pass
  Aabb restBox_;
  OrbitCamera camera_;
  bool cameraPlaced_ = false;
  ViewerOverlays overlays_;
  ViewerFrameStats stats_;
  ViewerLayout layout_;
  uint64_t appliedPose_ = ~uint64_t(0);
  int selectedWrinkle_ = -1;
  bool playing_ = false, loop_ = true;
  PlaybackClock playClock_;
  std::string status_;
  bool statusError_ = false;
  bool quit_ = false;
  std::optional<FrameEvaluator> evaluator_;
  uint64_t evaluatorScene_ = 0;
  int evaluatedFrame_ = 0;
  bool evaluated_ = false;
  FrameResult result_;
  bool timelineMode_ = true;
  int lastFrame_ = 0;
  uint64_t lastSlider_ = 0;
  MaskEditorState maskEditor_;
  std::unique_ptr<Ui> ui_;
  std::unique_ptr<ViewerDevices> devices_;
  std::unique_ptr<TransferPanel> transfer_;
  std::unique_ptr<ViewerFiles> files_;
  void* imgui_ = nullptr;  // ImGuiContext
};

}  // namespace mimic
