// The timeline panel: transport (play, pause, loop, frame step), the frame range, a time ruler
// with the playhead, the channel list and the curve editor of the shown channels: click,
// Shift+click and box selection, key drags snapped to frames, Bezier handles, numeric entry,
// framing, copy/paste, delete, interpolation and handle types, keyboard shortcuts. The editing
// logic is CurveEditor's (curve_editor.h) and the geometry CurveView's (curve_view.h); this file
// maps ImGui's mouse and keys onto them and draws. Every edit goes through the document, so it
// is undoable.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "mimic/render/render_scene.h"
#include "mimic/viewer/viewer.h"
#include "mimic/viewer/viewer_keys.h"
#include "viewer_ui.h"

namespace mimic {

namespace {

constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse |
                                         ImGuiWindowFlags_NoSavedSettings;
constexpr float kRulerHeight = 22.0f;
constexpr float kKeyRadius = 4.5f;
constexpr float kHandleRadius = 3.5f;
constexpr float kPickRadius = 7.5f;
constexpr float kDragThreshold = 3.0f;  // pixels before a press becomes a drag

// A whole-frame step for ruler labels that keeps them about 60 px apart.
int labelStep(double pixelsPerFrame) {
  for (int step : {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000})
    if (step * pixelsPerFrame >= 60.0) return step;
  return 2000;
}

const char* kInterpolations[] = {"constant", "linear", "bezier"};
const char* kExtrapolations[] = {"constant", "linear", "cyclic"};
const char* kHandleTypes[] = {"free", "aligned", "vector", "auto", "auto-clamped"};

ImVec2 im(glm::vec2 p) {
  return ImVec2(p.x, p.y);
}

ImU32 curveColour(size_t index, size_t count) {
  if (count == 1) return IM_COL32(120, 200, 255, 255);
  const glm::vec3 c = paletteColor(index);
  return IM_COL32(int(255 * c.x), int(255 * c.y), int(255 * c.z), 255);
}

// The curve editor's shortcut pressed this frame, if any (hid::viewerShortcuts()' table).
std::optional<CurveShortcut> curveShortcutPressed() {
  static const std::pair<const char*, CurveShortcut> kCommands[] = {
      {"select_all", CurveShortcut::SelectAll},  {"select_none", CurveShortcut::SelectNone},
      {"frame_all", CurveShortcut::FrameAll},    {"frame_selected", CurveShortcut::FrameSelected},
      {"delete", CurveShortcut::Delete},         {"copy", CurveShortcut::Copy},
      {"paste", CurveShortcut::PasteAtPlayhead},
  };
  const std::optional<std::string> command = pressedShortcut(hid::ShortcutScope::CurveEditor);
  if (command)
    for (const auto& [name, shortcut] : kCommands)
      if (*command == name) return shortcut;
  return std::nullopt;
}

}  // namespace

void Viewer::drawTimelinePanel() {
  Ui& ui = *ui_;
  const ImGuiIO& io = ImGui::GetIO();
  const float top = io.DisplaySize.y - layout_.timelineHeight;
  ImGui::SetNextWindowPos(ImVec2(0.0f, top), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, layout_.timelineHeight - kStatusHeight),
                           ImGuiCond_Always);
  ImGui::Begin("Timeline", nullptr, kPanelFlags);
  const Scene& scene = document_.scene();

  // Transport.
  if (ImGui::Button("|<")) document_.setFrame(scene.frameStart);
  ImGui::SameLine();
  if (ImGui::Button("<")) stepFrame(-1);
  ImGui::SameLine();
  if (ImGui::Button(playing_ ? "Pause" : "Play")) setPlaying(!playing_);
  ImGui::SameLine();
  if (ImGui::Button(">")) stepFrame(1);
  ImGui::SameLine();
  if (ImGui::Button(">|")) document_.setFrame(scene.frameEnd);
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &loop_);
  ImGui::SameLine();
  int frame = document_.frame();
  ImGui::SetNextItemWidth(90.0f);
  if (ImGui::InputInt("frame", &frame, 1, 10, ImGuiInputTextFlags_EnterReturnsTrue))
    document_.setFrame(std::clamp(frame, scene.frameStart, scene.frameEnd));
  ImGui::SameLine();
  ImGui::Text("%.3f s", document_.time());
  ImGui::SameLine();
  int range[2] = {scene.frameStart, scene.frameEnd};
  ImGui::SetNextItemWidth(110.0f);
  if (ImGui::InputInt2("range", range, ImGuiInputTextFlags_EnterReturnsTrue))
    report(document_.setFrameRange(range[0], range[1]));
  ImGui::SameLine();
  const std::vector<ChannelTarget> changed = document_.changedTargets();
  char keyLabel[64];
  std::snprintf(keyLabel, sizeof keyLabel, "Key changed (%zu)", changed.size());
  ImGui::BeginDisabled(changed.empty());
  if (ImGui::Button(keyLabel)) report(document_.keyChanged());
  ImGui::EndDisabled();

  // Channel list: a click shows one channel, Ctrl or Shift+click adds or removes one.
  CurveEditor& editor = ui.curveEditor;
  const float listWidth = std::min(240.0f, 0.25f * io.DisplaySize.x);
  ImGui::BeginChild("channels", ImVec2(listWidth, 0.0f), true);
  if (scene.channels.empty()) ImGui::TextDisabled("No channels: key a pose");
  for (const Channel& c : scene.channels) {
    const std::string name = toString(c.target);
    char label[160];
    std::snprintf(label, sizeof label, "%s  %zu keys", name.c_str(), c.curve.keys.size());
    if (ImGui::Selectable(label, editor.isShown(c.target))) {
      if (io.KeyCtrl || io.KeyShift)
        editor.toggleShown(c.target);
      else
        editor.show({c.target});
    }
  }
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginGroup();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  drawCurveEditor(avail.x, avail.y);
  ImGui::EndGroup();
  ImGui::End();
}

CurveEditor& Viewer::curveEditor() {
  return ui_->curveEditor;
}

const CurveView& Viewer::curveView() const {
  return ui_->curveView;
}

void Viewer::drawCurveEditor(float width, float height) {
  Ui& ui = *ui_;
  CurveEditor& editor = ui.curveEditor;
  const Scene& scene = document_.scene();
  const ImGuiIO& io = ImGui::GetIO();
  // Undo or another panel may have removed selected keys.
  editor.prune(document_);
  const bool hasSelection = !editor.selection().empty();

  // Tools. One row: insert, delete, interpolation, handles, the active key's frame and value,
  // framing, copy and paste.
  ImGui::BeginDisabled(editor.shown().empty());
  if (ImGui::Button("Insert key")) {
    const ChannelTarget target = editor.shown().front();
    if (Status st = document_.insertKey(target, document_.time(), document_.poseValue(target)); !st)
      report(st);
    else  // the new key becomes the selection
      report(
          editor.selectFrames(document_, target, {double(document_.frame())}, SelectMode::Replace));
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Key the first shown channel at the playhead");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!hasSelection);
  if (ImGui::Button("Delete")) report(editor.deleteSelection(document_));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Delete the selected keys (Delete, X)");
  ImGui::SameLine();
  // Looked up after Insert and Delete, which change the curves.
  std::vector<const Curve*> curves = editor.curves(document_);
  const std::optional<KeyRef> active = editor.activeKey();
  const std::optional<Key> activeKey =
      active ? std::optional<Key>(curves[active->curve]->keys[active->key]) : std::nullopt;
  int mode = activeKey ? int(activeKey->interpolation) : -1;
  ImGui::SetNextItemWidth(82.0f);
  if (ImGui::Combo("##interpolation", &mode, kInterpolations, 3))
    report(editor.setInterpolation(document_, Interpolation(mode)));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Interpolation of the selected keys");
  ImGui::SameLine();
  int handles = activeKey ? int(activeKey->rightType) : -1;
  ImGui::SetNextItemWidth(116.0f);
  if (ImGui::Combo("##handles", &handles, kHandleTypes, 5))
    report(editor.setHandleType(document_, HandleSides::Both, HandleType(handles)));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Handle type of the selected keys (both sides)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  // Numeric entry: the fields show the active key; Enter applies.
  ImGui::BeginDisabled(!activeKey);
  if (activeKey && !ImGui::IsAnyItemActive()) {
    ui.keyFrameField = activeKey->time * scene.fps;
    ui.keyValueField = activeKey->value;
  }
  ImGui::SetNextItemWidth(64.0f);
  if (ImGui::InputDouble("f##keyframe", &ui.keyFrameField, 0.0, 0.0, "%.2f",
                         ImGuiInputTextFlags_EnterReturnsTrue))
    report(editor.setKeyFrame(document_, ui.keyFrameField));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The selected key's frame");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(72.0f);
  if (ImGui::InputDouble("v##keyvalue", &ui.keyValueField, 0.0, 0.0, "%.4g",
                         ImGuiInputTextFlags_EnterReturnsTrue))
    report(editor.setKeyValue(document_, ui.keyValueField));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The selected key's value");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("All")) editor.frameAll(document_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Frame all keys (Home)");
  ImGui::SameLine();
  if (ImGui::Button("Sel")) editor.frameSelected(document_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Frame the selected keys (F)");
  ImGui::SameLine();
  ImGui::BeginDisabled(!hasSelection);
  if (ImGui::Button("Copy")) report(editor.copy(document_));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Copy the selected keys (Ctrl+C)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!editor.hasClipboard());
  if (ImGui::Button("Paste")) report(editor.paste(document_, document_.time()));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Paste at the playhead (Ctrl+V)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  const Curve* firstCurve = nullptr;
  for (const Curve* c : curves)
    if (c && !firstCurve) firstCurve = c;
  int extrapolation = firstCurve ? int(firstCurve->extrapolation) : -1;
  ImGui::BeginDisabled(!firstCurve);
  ImGui::SetNextItemWidth(82.0f);
  if (ImGui::Combo("##extrapolation", &extrapolation, kExtrapolations, 3))
    report(editor.setExtrapolation(document_, Extrapolation(extrapolation)));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Extrapolation of the shown channels");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (editor.shown().size() == 1)
    ImGui::TextDisabled("%s", toString(editor.shown().front()).c_str());
  else if (editor.shown().empty())
    ImGui::TextDisabled("select a channel");
  else
    ImGui::TextDisabled("%zu channels", editor.shown().size());
  // The tools may have edited the curves.
  editor.prune(document_);
  curves = editor.curves(document_);
  const bool anyCurve = std::any_of(curves.begin(), curves.end(), [](auto* c) { return c; });

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 size(std::max(width, 50.0f),
                    std::max(height - ImGui::GetFrameHeightWithSpacing(), 40.0f));
  ImGui::InvisibleButton("curve-editor", size,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  ui.curveEditorHovered = hovered;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                      IM_COL32(28, 28, 32, 255));

  const PixelRect plot{origin.x + 6.0f, origin.y + kRulerHeight + 6.0f, size.x - 12.0f,
                       size.y - kRulerHeight - 12.0f};
  if (editor.takeFramingRequest()) editor.frameAll(document_);
  CurveView view(plot, editor.range());

  // A mouse that left the window mid-drag keeps its last position (ImGui reports -FLT_MAX).
  glm::vec2 mouse(io.MousePos.x, io.MousePos.y);
  if (ImGui::IsMousePosValid())
    ui.lastCurveMouse = mouse;
  else
    mouse = ui.lastCurveMouse;
  const bool onRuler = mouse.y < origin.y + kRulerHeight;
  // Scrubbing on the ruler.
  if (hovered && onRuler && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) ui.scrubbing = true;
  if (ui.scrubbing) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      const int f = int(std::lround(view.toCurve(mouse).x * scene.fps));
      const int clamped = std::clamp(f, scene.frameStart, scene.frameEnd);
      if (clamped != document_.frame()) document_.setFrame(clamped);
    } else {
      ui.scrubbing = false;
    }
  }

  // Zoom (wheel: time; Ctrl+wheel: values) and pan (middle drag), about the cursor.
  if (hovered && io.MouseWheel != 0.0f) {
    const double f = std::pow(1.2, double(io.MouseWheel));
    view.zoom(io.KeyCtrl ? 1.0 : f, io.KeyCtrl ? f : 1.0, mouse);
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Middle)) ui.curveDrag = Ui::CurveDrag::Pan;
  if (ui.curveDrag == Ui::CurveDrag::Pan) {
    view.pan(glm::vec2(io.MouseDelta.x, io.MouseDelta.y));
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Middle)) ui.curveDrag = Ui::CurveDrag::None;
  }

  // A left press: a handle of a selected key, else a key, else the start of a box.
  if (hovered && !onRuler && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    ui.curveDragStart = mouse;
    if (std::optional<CurvePick> h =
            pickHandle(view, curves, editor.selection(), mouse, kPickRadius)) {
      ui.curveDrag = Ui::CurveDrag::Handle;
      ui.dragHandleKey = h->ref;
      ui.dragHandleSide = h->part == CurvePart::LeftHandle ? HandleSide::Left : HandleSide::Right;
    } else if (std::optional<CurvePick> k = pickKey(view, curves, mouse, kPickRadius)) {
      const bool wasSelected = editor.isSelected(k->ref);
      ui.dragClickedSelected = wasSelected && !io.KeyShift;
      if (io.KeyShift)
        editor.select({k->ref}, SelectMode::Toggle);
      else if (!wasSelected)
        editor.select({k->ref}, SelectMode::Replace);
      else
        editor.select({k->ref}, SelectMode::Add);  // makes it the active key
      ui.curveDrag = editor.isSelected(k->ref) ? Ui::CurveDrag::Keys : Ui::CurveDrag::None;
    } else {
      ui.curveDrag = Ui::CurveDrag::Box;
    }
  }
  const bool leftDown = ImGui::IsMouseDown(ImGuiMouseButton_Left);
  const glm::vec2 dragPixels = mouse - ui.curveDragStart;
  const bool dragged = std::abs(dragPixels.x) + std::abs(dragPixels.y) >= kDragThreshold;

  // What the drag would do, applied to copies of the curves: the preview is exactly the edit.
  std::vector<std::optional<Curve>> preview(curves.size());
  std::vector<KeySelection> previewSelected(curves.size());
  if (ui.curveDrag == Ui::CurveDrag::Keys && dragged) {
    const glm::dvec2 d = view.deltaToCurve(dragPixels);
    const double dt = editor.snappedOffset(document_, d.x);
    for (size_t c = 0; c < curves.size(); ++c) {
      const KeySelection keys = editor.selectedKeysOf(c);
      if (keys.empty() || !curves[c]) continue;
      Curve copy = *curves[c];
      if (Expected<KeySelection> moved = moveKeysInPlace(copy, keys, dt, d.y)) {
        previewSelected[c] = *moved;
        preview[c] = std::move(copy);
      }
    }
    if (!leftDown) {
      report(editor.moveSelection(document_, d.x, d.y, true));
      ui.curveDrag = Ui::CurveDrag::None;
    }
  } else if (ui.curveDrag == Ui::CurveDrag::Handle && dragged) {
    const KeyRef r = ui.dragHandleKey;
    const glm::dvec2 p = view.toCurve(mouse);
    if (r.curve < curves.size() && curves[r.curve]) {
      Curve copy = *curves[r.curve];
      if (setHandlePosition(r.key, ui.dragHandleSide, p)->apply(copy)) {
        preview[r.curve] = std::move(copy);
        previewSelected[r.curve] = editor.selectedKeysOf(r.curve);
      }
    }
    if (!leftDown) {
      report(editor.moveHandle(document_, r, ui.dragHandleSide, p));
      ui.curveDrag = Ui::CurveDrag::None;
    }
  } else if (ui.curveDrag == Ui::CurveDrag::Box && !leftDown) {
    if (dragged)
      editor.select(keysInBox(view, curves, ui.curveDragStart, mouse), io.KeyShift ? SelectMode::Add
                                                                       : io.KeyCtrl
                                                                           ? SelectMode::Toggle
                                                                           : SelectMode::Replace);
    else if (!io.KeyShift)
      editor.selectNone();
    ui.curveDrag = Ui::CurveDrag::None;
  } else if ((ui.curveDrag == Ui::CurveDrag::Keys || ui.curveDrag == Ui::CurveDrag::Handle) &&
             !leftDown) {
    // A click without a drag on a key that was selected selects that key alone.
    if (ui.curveDrag == Ui::CurveDrag::Keys && ui.dragClickedSelected) {
      if (std::optional<CurvePick> k = pickKey(view, curves, mouse, kPickRadius))
        editor.select({k->ref}, SelectMode::Replace);
    }
    ui.curveDrag = Ui::CurveDrag::None;
  }

  if (hovered && !io.WantTextInput)
    if (std::optional<CurveShortcut> s = curveShortcutPressed()) {
      if (*s == CurveShortcut::FrameAll || *s == CurveShortcut::FrameSelected)
        view = CurveView(plot, *s == CurveShortcut::FrameAll ? editor.framingAll(document_)
                                                             : editor.framingSelected(document_));
      else
        report(editor.run(document_, *s));
    }
  editor.setRange(view.range());
  ui.curveView = view;
  curves = editor.curves(document_);
  preview.resize(curves.size());
  previewSelected.resize(curves.size());

  // Ruler over the visible frames.
  const CurveRange& r = view.range();
  const double pixelsPerFrame = plot.width / ((r.t1 - r.t0) * scene.fps);
  const int step = labelStep(pixelsPerFrame);
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + kRulerHeight),
                      IM_COL32(45, 45, 52, 255));
  draw->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), true);
  const int firstFrame = int(std::floor(r.t0 * scene.fps / step)) * step;
  for (int f = firstFrame; f <= int(std::ceil(r.t1 * scene.fps)); f += step) {
    const float x = view.x(f / scene.fps);
    if (x < plot.x - 0.5f) continue;  // a label left of the plot would be cut in half
    draw->AddLine(ImVec2(x, origin.y + kRulerHeight - 6.0f), ImVec2(x, origin.y + kRulerHeight),
                  IM_COL32(160, 160, 170, 255));
    draw->AddLine(ImVec2(x, plot.y), ImVec2(x, plot.y + plot.height), IM_COL32(50, 50, 58, 255));
    char text[16];
    std::snprintf(text, sizeof text, "%d", f);
    draw->AddText(ImVec2(x + 2.0f, origin.y + 2.0f), IM_COL32(200, 200, 210, 255), text);
  }
  // Outside the frame range, shaded.
  const float rangeStart = view.x(scene.frameStart / scene.fps);
  const float rangeEnd = view.x(scene.frameEnd / scene.fps);
  if (rangeStart > plot.x)
    draw->AddRectFilled(ImVec2(plot.x, plot.y), ImVec2(rangeStart, plot.y + plot.height),
                        IM_COL32(0, 0, 0, 60));
  if (rangeEnd < plot.x + plot.width)
    draw->AddRectFilled(ImVec2(rangeEnd, plot.y), ImVec2(plot.x + plot.width, plot.y + plot.height),
                        IM_COL32(0, 0, 0, 60));

  // The curves, their keys, and the handles of the selected keys.
  draw->PushClipRect(ImVec2(plot.x - kKeyRadius, plot.y - kKeyRadius),
                     ImVec2(plot.x + plot.width + kKeyRadius, plot.y + plot.height + kKeyRadius),
                     true);
  for (size_t c = 0; c < curves.size(); ++c) {
    if (!curves[c]) continue;
    const Curve& curve = preview[c] ? *preview[c] : *curves[c];
    const ImU32 colour = curveColour(c, curves.size());
    std::vector<ImVec2> points;
    const int samples = std::max(2, int(plot.width / 2.0f));
    for (int i = 0; i <= samples; ++i) {
      const double t = r.t0 + (r.t1 - r.t0) * i / samples;
      points.push_back(ImVec2(view.x(t), view.y(evaluateCurve(curve, t))));
    }
    draw->AddPolyline(points.data(), int(points.size()), colour, 0, 1.5f);
    const KeySelection selected = preview[c] ? previewSelected[c] : editor.selectedKeysOf(c);
    for (size_t k = 0; k < curve.keys.size(); ++k) {
      const Key& key = curve.keys[k];
      const bool isSelected = std::find(selected.begin(), selected.end(), k) != selected.end();
      const ImVec2 p = im(view.toPixel({key.time, key.value}));
      if (isSelected)
        for (HandleSide side : {HandleSide::Left, HandleSide::Right}) {
          if (!handleShown(curve, k, side)) continue;
          const ImVec2 h = im(view.toPixel(key.handle(side)));
          draw->AddLine(p, h, IM_COL32(200, 200, 120, 220), 1.0f);
          const bool derived = isDerived(key.type(side));
          draw->AddRectFilled(ImVec2(h.x - kHandleRadius, h.y - kHandleRadius),
                              ImVec2(h.x + kHandleRadius, h.y + kHandleRadius),
                              derived ? IM_COL32(150, 220, 120, 255) : IM_COL32(235, 200, 90, 255));
        }
      draw->AddCircleFilled(
          p, kKeyRadius, isSelected ? IM_COL32(255, 170, 40, 255) : IM_COL32(230, 230, 235, 255));
    }
  }
  draw->PopClipRect();
  if (anyCurve) {
    char text[64];
    std::snprintf(text, sizeof text, "%.3g", r.v1);
    draw->AddText(ImVec2(plot.x + 2.0f, plot.y), IM_COL32(150, 150, 160, 255), text);
    std::snprintf(text, sizeof text, "%.3g", r.v0);
    draw->AddText(ImVec2(plot.x + 2.0f, plot.y + plot.height - 14.0f), IM_COL32(150, 150, 160, 255),
                  text);
  }
  // The box being dragged.
  if (ui.curveDrag == Ui::CurveDrag::Box && dragged) {
    const ImVec2 a = im(ui.curveDragStart), b = im(mouse);
    draw->AddRectFilled(a, b, IM_COL32(120, 170, 255, 40));
    draw->AddRect(a, b, IM_COL32(120, 170, 255, 200));
  }
  // Playhead.
  const float px = view.x(document_.time());
  draw->AddLine(ImVec2(px, origin.y), ImVec2(px, origin.y + size.y), IM_COL32(255, 80, 60, 255),
                2.0f);
  draw->PopClipRect();
}

}  // namespace mimic
