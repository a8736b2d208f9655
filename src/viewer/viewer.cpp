// The viewer's frame: simulation, viewport and input. The panels are in viewer_panels.cpp and
// viewer_timeline.cpp.
#include "mimic/viewer/viewer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <glm/geometric.hpp>

#include "mimic/viewer/viewer_keys.h"
#include "mimic/viewer/viewer_transfer.h"
#include "viewer_files.h"
#include "viewer_ui.h"

namespace mimic {

namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

FaceRigOptions rigOptions(const Scene& scene) {
  FaceRigOptions o;
  o.springs = springModelOptions(scene.skin);
  o.solver = springSolverOptions(scene.skin);
  return o;
}

}  // namespace

Status ViewerOptions::validate() const {
  if (samples < 1 || samples > 16) return Error{"viewer samples must be in [1, 16]"};
  if (!(maxSimulatedFrame > 0.0 && maxSimulatedFrame <= 1.0))
    return Error{"viewer maxSimulatedFrame must be in (0, 1] seconds"};
  if (!(autosaveSeconds >= 0.0)) return Error{"viewer autosaveSeconds must be >= 0"};
  return {};
}

ViewerLayout ViewerLayout::forWindow(int width, int height, float menuHeight) {
  ViewerLayout l;
  l.menuHeight = menuHeight;
  l.leftWidth = std::clamp(0.24f * float(width), 200.0f, 340.0f);
  l.rightWidth = std::clamp(0.22f * float(width), 190.0f, 320.0f);
  l.timelineHeight = std::clamp(0.3f * float(height), 150.0f, 300.0f) + kStatusHeight;
  l.viewportX = int(l.leftWidth);
  l.viewportY = int(menuHeight);
  l.viewportWidth = std::max(1, width - int(l.leftWidth) - int(l.rightWidth));
  l.viewportHeight = std::max(1, height - int(menuHeight) - int(l.timelineHeight));
  return l;
}

Viewer::Viewer(ViewerDocument document) : document_(std::move(document)) {}

Expected<std::unique_ptr<Viewer>> Viewer::create(ViewerDocument document,
                                                 const ViewerOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  std::unique_ptr<Viewer> v(new Viewer(std::move(document)));
  v->options_ = options;
  v->ui_ = std::make_unique<Ui>();
  Expected<std::unique_ptr<ViewerDevices>> devices = ViewerDevices::create(options.devices);
  if (!devices) return devices.error();
  v->devices_ = std::move(*devices);
  for (const std::string& p : v->devices_->input().profileProblems()) v->setStatus(p, true);
  v->transfer_ = std::make_unique<TransferPanel>(*v);
  SceneRendererOptions ro;
  ro.samples = options.samples;
  ro.shaderDirectory = options.shaderDirectory;
  Expected<std::unique_ptr<SceneRenderer>> renderer = SceneRenderer::create(ro);
  if (!renderer) return renderer.error();
  v->renderer_ = std::move(*renderer);
  if (Status st = v->rebuildFace(); !st) return st.error();

  IMGUI_CHECKVERSION();
  ImGuiContext* context = ImGui::CreateContext();
  v->imgui_ = context;
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; nothing to remember between runs
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 0.0f;
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    ImGui::DestroyContext(context);
    v->imgui_ = nullptr;
    return Error{"Dear ImGui's OpenGL 3 renderer could not start (no OpenGL 3.3 functions?)"};
  }
  glGenQueries(2, v->ui_->drawQueries);
  v->initFiles();
  return v;
}

Viewer::~Viewer() {
  if (imgui_) {
    ImGui::SetCurrentContext(static_cast<ImGuiContext*>(imgui_));
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext(static_cast<ImGuiContext*>(imgui_));
  }
  if (ui_ && ui_->drawQueries[0]) glDeleteQueries(2, ui_->drawQueries);
}

Status Viewer::rebuildFace(bool keepView) {
  Expected<FaceRig> rig = FaceRig::create(document_.mask(), rigOptions(document_.scene()));
  if (!rig) return rig.error();
  Expected<WrinkleBulge> bulge = WrinkleBulge::create(rig->restMesh(), document_.mask());
  if (!bulge) return bulge.error();
  Expected<MouthCavity> cavity = MouthCavity::create(rig->restMesh());
  if (!cavity) return cavity.error();
  rig_.emplace(std::move(*rig));
  bulge_.emplace(std::move(*bulge));
  cavity_.emplace(std::move(*cavity));
  mesh_ = rig_->restMesh().mesh;
  restBox_ = boundingBox(mesh_.positions);
  appliedPose_ = ~uint64_t(0);
  evaluator_.reset();
  evaluated_ = false;
  maskEditor_.builtMaskRevision = document_.maskRevision();
  if (keepView) {
    selectWrinkle(selectedWrinkle_);
    updateMesh();
    return {};
  }
  timelineMode_ = true;
  lastFrame_ = document_.frame();
  lastSlider_ = document_.sliderRevision();
  cameraPlaced_ = false;
  selectedWrinkle_ = -1;
  maskEditor_.pointI = maskEditor_.pointJ = -1;
  updateMesh();
  return {};
}

Status Viewer::openScene(const std::filesystem::path& path) {
  if (Status st = adoptDocument(ViewerDocument::open(path), path.string()); !st) return st;
  playing_ = false;
  ui_->curveEditor = CurveEditor{};
  setStatus("opened " + path.string(), false);
  afterOpen();
  return {};
}

Status Viewer::adoptDocument(Expected<ViewerDocument> doc, const std::string& source) {
  if (!doc) {
    setStatus(doc.error().message, true);
    return doc.error();
  }
  ViewerDocument previous = std::move(document_);
  document_ = std::move(*doc);
  if (Status st = rebuildFace(); !st) {
    document_ = std::move(previous);
    setStatus(source + ": " + st.error().message, true);
    return st;
  }
  return {};
}

void Viewer::setStatus(std::string message, bool error) {
  status_ = std::move(message);
  statusError_ = error;
}

void Viewer::report(const Status& st) {
  if (!st) setStatus(st.error().message, true);
}

void Viewer::frameAll() {
  const float aspect = float(layout_.viewportWidth) / float(std::max(layout_.viewportHeight, 1));
  const Aabb box = transfer_->placing() ? viewBox() : boundingBox(mesh_.positions);
  camera_.frameAll(box, aspect > 0 ? aspect : 1.0f);
}

void Viewer::selectWrinkle(int index) {
  selectedWrinkle_ = index >= 0 && size_t(index) < document_.mask().wrinkles.size() ? index : -1;
}

void Viewer::showChannel(const ChannelTarget& target) {
  ui_->curveEditor.show({target});
}

Status Viewer::selectKeys(const KeySelection& keys) {
  CurveEditor& e = ui_->curveEditor;
  if (e.shown().empty()) return Error{"no channel is shown in the curve editor"};
  return e.selectIndices(document_, e.shown().front(), keys, SelectMode::Replace);
}

void Viewer::setPlaying(bool playing) {
  if (playing && !playing_) playClock_.start();
  playing_ = playing;
}

void Viewer::stepFrame(int delta) {
  const Scene& s = document_.scene();
  int f = document_.frame() + delta;
  if (loop_ && f > s.frameEnd) f = s.frameStart;
  if (loop_ && f < s.frameStart) f = s.frameEnd;
  document_.setFrame(std::clamp(f, s.frameStart, s.frameEnd));
}

void Viewer::requestQuit() {
  if (document_.isDirty())
    ui_->confirmQuit = true;
  else
    quit_ = true;
}

SettleSummary Viewer::settle() {
  if (Status st = rig_->setAmplitudes(document_.pose().amplitudes); !st) report(st);
  appliedPose_ = document_.poseRevision();
  if (timelineMode_) goLive();
  const SettleSummary s = rig_->settle();
  updateMesh();
  return s;
}

void Viewer::advancePlayback(double elapsed) {
  if (!playing_) return;
  const Scene& s = document_.scene();
  const int frames = playClock_.advance(elapsed, s.fps);
  stats_.playbackStep = frames;
  stats_.playbackAdvanced = playClock_.advanced();
  stats_.playbackShown = playClock_.shown();
  if (frames == 0) return;
  // One jump to where real time has got to; the frames in between are dropped.
  const int f = document_.frame();
  if (loop_) {
    const int length = s.frameEnd - s.frameStart + 1;
    const int from = std::clamp(f, s.frameStart, s.frameEnd) - s.frameStart;
    document_.setFrame(s.frameStart + int((int64_t(from) + frames) % length));
    return;
  }
  if (f >= s.frameEnd) {
    playing_ = false;
    return;
  }
  document_.setFrame(std::min(s.frameEnd, f + frames));
  if (document_.frame() >= s.frameEnd) playing_ = false;
}

void Viewer::simulate(double elapsed) {
  if (appliedPose_ != document_.poseRevision()) {
    report(rig_->setAmplitudes(document_.pose().amplitudes));
    appliedPose_ = document_.poseRevision();
  }
  // A frame with the clock stopped (a script's screenshot, a redraw) simulates nothing and
  // keeps the last frame's figures.
  if (elapsed <= 0.0) return;
  stats_.elapsed = elapsed;
  const double dt = std::min(elapsed, options_.maxSimulatedFrame);
  const Clock::time_point start = Clock::now();
  const StepSummary step = rig_->advance(float(dt));
  stats_.substeps = step.substeps;
  stats_.unstable = step.clamped;
  stats_.simulated = dt;
  stats_.simulationMs = millisecondsSince(start);
  // Behind: the frame skipped time, or computing it took longer than the time it covers (the
  // next frame will then come late and be capped).
  stats_.behind = elapsed > options_.maxSimulatedFrame || stats_.simulationMs > 1000.0 * dt;
  stats_.realTimeRatio = 0.9 * stats_.realTimeRatio + 0.1 * (dt / elapsed);
}

void Viewer::goLive() {
  // The live skin continues from the frame on screen.
  if (evaluator_ && evaluated_ && evaluator_->simulatedFrame() == evaluatedFrame_)
    report(rig_->restoreState(evaluator_->rig().saveState()));
  timelineMode_ = false;
}

Status Viewer::showTimelineFrame() {
  const int frame = document_.frame();
  if (!evaluator_ || evaluatorScene_ != document_.sceneRevision()) {
    Expected<FrameEvaluator> e = FrameEvaluator::create(document_.scene(), document_.mask());
    if (!e) return e.error();
    evaluator_.emplace(std::move(*e));
    evaluatorScene_ = document_.sceneRevision();
    evaluated_ = false;
  }
  if (evaluated_ && evaluatedFrame_ == frame) return {};
  if (Status st = evaluator_->evaluate(frame, &result_); !st) return st;
  evaluator_->meshOf(result_, &mesh_);
  evaluated_ = true;
  evaluatedFrame_ = frame;
  lastBulgeDepth_ = result_.bulge.wrinkleDepth;
  stats_.simulationMs = 1000.0 * result_.timings.simulation;
  stats_.bulgeMs = 1000.0 * result_.timings.bulge;
  stats_.normalsMs = 1000.0 * result_.timings.normals;
  stats_.substeps = 0;
  stats_.unstable = result_.unstable;
  return {};
}

void Viewer::updateMesh() {
  std::vector<glm::vec3> positions = rig_->positions();
  const Clock::time_point start = Clock::now();
  BulgeParams params;
  params.age = document_.pose().age;
  params.skin = skinAgeParameters(document_.scene().skin);
  params.emphasis = document_.pose().emphasis;
  const BulgeSummary b = bulge_->apply(positions, params);
  if (!b.ok) setStatus("wrinkle bulges: " + b.message, true);
  lastBulgeDepth_ = b.wrinkleDepth;
  stats_.bulgeMs = millisecondsSince(start);
  const Clock::time_point normals = Clock::now();
  mesh_.normals = computeVertexNormals(positions, mesh_.triangles);
  mesh_.positions = std::move(positions);
  stats_.normalsMs = millisecondsSince(normals);
}

Status Viewer::drawViewport(const FrameTarget& target) {
  const float aspect = float(layout_.viewportWidth) / float(layout_.viewportHeight);
  if (!cameraPlaced_) {
    camera_ = OrbitCamera::fromScene(document_.scene().camera, restBox_, aspect);
    cameraPlaced_ = true;
  }
  RenderScene scene;
  scene.mesh = &mesh_;
  InteriorSurface mouth;  // behind the lips' opening
  setMouthInterior(*cavity_, mesh_.positions, &mouth);
  scene.interiors = {&mouth, 1};
  const Aabb box = viewBox();
  const float radius = 0.5f * glm::length(box.size()) + glm::length(camera_.target - box.center());
  scene.camera = camera_.toCamera(radius);
  const SceneLights& lights = document_.scene().lights;
  scene.lights.key.direction = glm::vec3(lights.key.direction);
  scene.lights.key.intensity = float(lights.key.intensity);
  scene.lights.fill.direction = glm::vec3(lights.fill.direction);
  scene.lights.fill.intensity = float(lights.fill.intensity);
  scene.wireframe = overlays_.wireframe;
  const MaskMesh& rest = rig_->restMesh();
  if (overlays_.wrinkles)
    for (size_t w = 0; w < rest.wrinkles.size(); ++w) {
      Polyline line;
      for (uint32_t v : rest.wrinkles[w].vertices) line.points.push_back(mesh_.positions[v]);
      const bool selected = int(w) == selectedWrinkle_;
      line.color = selected ? glm::vec3(1.0f) : paletteColor(w);
      line.widthPixels = selected ? 5.0f : 2.5f;
      scene.lines.push_back(std::move(line));
    }
  if (overlays_.points)
    for (const PointVertex& p : rest.points)
      scene.markers.push_back({mesh_.positions[p.vertex], {1.0f, 0.85f, 0.1f}, 4.0f, false});
  addMaskOverlays(scene);
  if (transfer_->placing()) transfer_->decorate(scene);
  FrameTarget viewport = target;
  viewport.x = target.x + layout_.viewportX;
  viewport.y = target.y + target.height - layout_.viewportY - layout_.viewportHeight;
  viewport.width = layout_.viewportWidth;
  viewport.height = layout_.viewportHeight;

  // GPU time of the viewport, read one frame late so the pipeline never stalls.
  Ui& ui = *ui_;
  const GLuint query = ui.drawQueries[ui.queryFrame % 2];
  const GLuint previous = ui.drawQueries[(ui.queryFrame + 1) % 2];
  if (ui.queryFrame > 0) {
    GLint available = 0;
    glGetQueryObjectiv(previous, GL_QUERY_RESULT_AVAILABLE, &available);
    if (available) {
      GLuint64 ns = 0;
      glGetQueryObjectui64v(previous, GL_QUERY_RESULT, &ns);
      stats_.drawMs = double(ns) * 1e-6;
    }
  }
  glBeginQuery(GL_TIME_ELAPSED, query);
  Status st = renderer_->drawColor(scene, viewport);
  glEndQuery(GL_TIME_ELAPSED);
  ++ui.queryFrame;
  return st;
}

void Viewer::pickWrinkle(float x, float y) {
  const MaskPick pick = pickAt(x, y);
  if (pick.kind == MaskPick::Kind::ControlPoint) {
    report(selectControlPoint(pick.i, pick.j));
    return;
  }
  maskEditor_.pointI = maskEditor_.pointJ = -1;
  selectWrinkle(pick.kind == MaskPick::Kind::Wrinkle ? pick.wrinkle : -1);
}

void Viewer::handleViewportInput() {
  ImGuiIO& io = ImGui::GetIO();
  Ui& ui = *ui_;
  const ImVec2 m = io.MousePos;
  const bool inside =
      m.x >= float(layout_.viewportX) && m.x < float(layout_.viewportX + layout_.viewportWidth) &&
      m.y >= float(layout_.viewportY) && m.y < float(layout_.viewportY + layout_.viewportHeight);
  // A press on a control point while editing the mask drags the point, not the camera.
  if (handleMaskDrag(!io.WantCaptureMouse && inside)) return;
  if (!io.WantCaptureMouse && inside) {
    for (int b = 0; b < 3; ++b)
      if (ImGui::IsMouseClicked(b)) {
        ui.dragButton = b;
        ui.dragMoved = false;
        if (b == ImGuiMouseButton_Left && !io.KeyShift) (void)transfer_->beginDrag({m.x, m.y});
      }
    if (io.MouseWheel != 0.0f) camera_.zoom(io.MouseWheel);
  }
  if (ui.dragButton >= 0) {
    const int b = ui.dragButton;
    const ImVec2 d = io.MouseDelta;
    if (ImGui::IsMouseDragging(b, 3.0f)) ui.dragMoved = true;
    if (ui.dragMoved && (d.x != 0.0f || d.y != 0.0f)) {
      const bool pan = b == ImGuiMouseButton_Middle || (b == ImGuiMouseButton_Left && io.KeyShift);
      if (transfer_->dragging())
        transfer_->dragTo({m.x, m.y});
      else if (pan)
        camera_.pan(d.x, d.y, float(layout_.viewportHeight));
      else if (b == ImGuiMouseButton_Left)
        camera_.orbit(d.x, d.y);
      else if (b == ImGuiMouseButton_Right)
        camera_.zoom(-d.y * 0.05f);
    }
    if (ImGui::IsMouseReleased(b)) {
      if (transfer_->dragging()) {
        transfer_->endDrag();
      } else if (!ui.dragMoved && b == ImGuiMouseButton_Left) {
        if (transfer_->placing())
          transfer_->click({m.x, m.y});
        else
          pickWrinkle(m.x, m.y);
      }
      ui.dragButton = -1;
    }
  }
  // Over the curve editor, F frames its selected keys instead.
  if (!io.WantCaptureKeyboard && !ui.curveEditorHovered &&
      pressedShortcut(hid::ShortcutScope::Viewport) == "frame_all")
    frameAll();
}

Status Viewer::frame(double elapsedSeconds, const FrameTarget& target) {
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(imgui_));
  const Clock::time_point uiStart = Clock::now();
  // Playback pressed in this frame's panels starts counting from the next frame: this frame's
  // elapsed time passed before the press.
  const bool wasPlaying = playing_;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  layout_ = ViewerLayout::forWindow(target.width, target.height, ImGui::GetFrameHeight());
  drawMenu();
  if (transfer_->isOpen())
    transfer_->draw(0.0f, layout_.menuHeight, layout_.leftWidth, float(layout_.viewportHeight));
  else
    drawActionsPanel();
  drawFacePanel();
  drawMaskPanel();
  drawTimelinePanel();
  drawStatusLine();
  drawPopups();
  devices_->drawPanels(*this);
  handleShortcuts();
  devices_->handleKeys(*this);
  handleViewportInput();
  const double uiMs = millisecondsSince(uiStart);

  syncMaskRig();
  advancePlayback(wasPlaying ? elapsedSeconds : 0.0);
  devices_->update(*this, elapsedSeconds);
  if (document_.frame() != lastFrame_) {
    lastFrame_ = document_.frame();
    timelineMode_ = true;
  }
  if (document_.sliderRevision() != lastSlider_) {
    lastSlider_ = document_.sliderRevision();
    if (timelineMode_) goLive();
  }
  if (timelineMode_) {
    if (Status st = showTimelineFrame(); !st) {
      setStatus(st.error().message, true);
      goLive();
    }
    // Playback keeps real time; "behind" means this frame dropped frames to do so.
    if (elapsedSeconds > 0.0) {
      stats_.elapsed = elapsedSeconds;
      stats_.behind = playing_ && stats_.playbackStep > 1;
      stats_.realTimeRatio = 1.0;
    }
  }
  if (!timelineMode_) {
    simulate(elapsedSeconds);
    updateMesh();
  }
  if (overlays_.timings) drawTimingsOverlay();
  tickAutosave(elapsedSeconds);

  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  glDisable(GL_SCISSOR_TEST);
  glViewport(target.x, target.y, target.width, target.height);
  glClearColor(0.1f, 0.1f, 0.11f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  Status st = drawViewport(target);
  const Clock::time_point renderStart = Clock::now();
  ImGui::Render();
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  glViewport(target.x, target.y, target.width, target.height);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  stats_.uiMs = uiMs + millisecondsSince(renderStart);
  return st;
}

}  // namespace mimic
