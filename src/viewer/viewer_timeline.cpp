// The timeline panel: transport (play, pause, loop, frame step), the frame range, a time ruler
// with the playhead, the channel list and a curve editor for the selected channel (select and
// move keys with snapping to frames, insert at the playhead, delete, interpolation). Every edit
// goes through the document, so it is undoable.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "mimic/viewer/viewer.h"
#include "viewer_ui.h"

namespace mimic {

namespace {

constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse |
                                         ImGuiWindowFlags_NoSavedSettings;
constexpr float kRulerHeight = 22.0f;
constexpr float kKeyRadius = 4.5f;

// Maps (time, value) to the editor's pixels and back.
struct CurveView {
  ImVec2 origin, size;  // the plot area, screen pixels
  double t0 = 0, t1 = 1, v0 = 0, v1 = 1;
  float x(double t) const { return origin.x + float((t - t0) / (t1 - t0)) * size.x; }
  float y(double v) const { return origin.y + size.y - float((v - v0) / (v1 - v0)) * size.y; }
  double time(float px) const { return t0 + double(px - origin.x) / size.x * (t1 - t0); }
  double valuePerPixel() const { return (v1 - v0) / size.y; }
  double timePerPixel() const { return (t1 - t0) / size.x; }
};

// A whole-frame step for ruler labels that keeps them about 60 px apart.
int labelStep(double pixelsPerFrame) {
  for (int step : {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000})
    if (step * pixelsPerFrame >= 60.0) return step;
  return 2000;
}

const char* kInterpolations[] = {"constant", "linear", "bezier"};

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

  // Channel list.
  const float listWidth = std::min(240.0f, 0.25f * io.DisplaySize.x);
  ImGui::BeginChild("channels", ImVec2(listWidth, 0.0f), true);
  if (scene.channels.empty()) ImGui::TextDisabled("No channels: key a pose");
  for (const Channel& c : scene.channels) {
    const std::string name = toString(c.target);
    char label[160];
    std::snprintf(label, sizeof label, "%s  %zu keys", name.c_str(), c.curve.keys.size());
    const bool selected = ui.selectedChannel && *ui.selectedChannel == c.target;
    if (ImGui::Selectable(label, selected)) {
      ui.selectedChannel = c.target;
      ui.selectedKeys.clear();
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

void Viewer::drawCurveEditor(float width, float height) {
  Ui& ui = *ui_;
  const Scene& scene = document_.scene();
  const Channel* channel = ui.selectedChannel ? scene.findChannel(*ui.selectedChannel) : nullptr;
  if (!channel) ui.selectedKeys.clear();
  // Selection indices can outlive an undo that removed keys.
  if (channel)
    ui.selectedKeys.erase(std::remove_if(ui.selectedKeys.begin(), ui.selectedKeys.end(),
                                         [&](size_t k) { return k >= channel->curve.keys.size(); }),
                          ui.selectedKeys.end());

  // Tools for the selected channel's keys.
  ImGui::BeginDisabled(!channel);
  if (ImGui::Button("Insert key") && channel)
    report(document_.insertKey(channel->target, document_.time(),
                               document_.poseValue(channel->target)));
  ImGui::SameLine();
  ImGui::BeginDisabled(ui.selectedKeys.empty());
  if (ImGui::Button("Delete keys") && channel) {
    report(document_.deleteKeys(channel->target, ui.selectedKeys));
    ui.selectedKeys.clear();
  }
  ImGui::SameLine();
  int mode = -1;
  if (channel && !ui.selectedKeys.empty())
    mode = int(channel->curve.keys[ui.selectedKeys.front()].interpolation);
  ImGui::SetNextItemWidth(110.0f);
  if (ImGui::Combo("interpolation", &mode, kInterpolations, 3) && channel)
    report(document_.setInterpolation(channel->target, ui.selectedKeys, Interpolation(mode)));
  ImGui::EndDisabled();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("%s", channel ? toString(channel->target).c_str() : "select a channel");

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 size(std::max(width, 50.0f),
                    std::max(height - ImGui::GetFrameHeightWithSpacing(), 40.0f));
  ImGui::InvisibleButton("curve-editor", size,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                      IM_COL32(28, 28, 32, 255));

  CurveView view;
  view.origin = ImVec2(origin.x + 6.0f, origin.y + kRulerHeight + 6.0f);
  view.size = ImVec2(size.x - 12.0f, size.y - kRulerHeight - 12.0f);
  view.t0 = (scene.frameStart - 1) / scene.fps;
  view.t1 = (scene.frameEnd + 1) / scene.fps;
  view.v0 = 0.0;
  view.v1 = 1.0;
  if (channel) {
    double lo = channel->curve.keys.front().value, hi = lo;
    for (const Key& k : channel->curve.keys) {
      lo = std::min({lo, k.value, k.left.y, k.right.y});
      hi = std::max({hi, k.value, k.left.y, k.right.y});
    }
    const double pad = std::max(0.1 * (hi - lo), 0.05);
    view.v0 = lo - pad;
    view.v1 = hi + pad;
  }

  // Ruler.
  const double pixelsPerFrame = view.size.x / ((view.t1 - view.t0) * scene.fps);
  const int step = labelStep(pixelsPerFrame);
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + kRulerHeight),
                      IM_COL32(45, 45, 52, 255));
  for (int f = (scene.frameStart / step) * step; f <= scene.frameEnd; f += step) {
    if (f < scene.frameStart) continue;
    const float x = view.x(f / scene.fps);
    draw->AddLine(ImVec2(x, origin.y + kRulerHeight - 6.0f), ImVec2(x, origin.y + kRulerHeight),
                  IM_COL32(160, 160, 170, 255));
    draw->AddLine(ImVec2(x, view.origin.y), ImVec2(x, view.origin.y + view.size.y),
                  IM_COL32(50, 50, 58, 255));
    char text[16];
    std::snprintf(text, sizeof text, "%d", f);
    draw->AddText(ImVec2(x + 2.0f, origin.y + 2.0f), IM_COL32(200, 200, 210, 255), text);
  }
  // Frame range shading.
  draw->AddRectFilled(ImVec2(view.x(view.t0), view.origin.y),
                      ImVec2(view.x(scene.frameStart / scene.fps), view.origin.y + view.size.y),
                      IM_COL32(0, 0, 0, 60));
  draw->AddRectFilled(ImVec2(view.x(scene.frameEnd / scene.fps), view.origin.y),
                      ImVec2(view.x(view.t1), view.origin.y + view.size.y), IM_COL32(0, 0, 0, 60));

  const ImVec2 mouse = ImGui::GetIO().MousePos;
  const bool onRuler = mouse.y < origin.y + kRulerHeight;
  // Scrubbing on the ruler.
  if (hovered && onRuler && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) ui.scrubbing = true;
  if (ui.scrubbing) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      const int f = int(std::lround(view.time(mouse.x) * scene.fps));
      const int clamped = std::clamp(f, scene.frameStart, scene.frameEnd);
      if (clamped != document_.frame()) document_.setFrame(clamped);
    } else {
      ui.scrubbing = false;
    }
  }

  // Key selection and dragging.
  auto keyAt = [&](ImVec2 p) -> std::optional<size_t> {
    if (!channel) return std::nullopt;
    for (size_t k = 0; k < channel->curve.keys.size(); ++k) {
      const Key& key = channel->curve.keys[k];
      const float dx = view.x(key.time) - p.x, dy = view.y(key.value) - p.y;
      if (dx * dx + dy * dy <= (kKeyRadius + 3.0f) * (kKeyRadius + 3.0f)) return k;
    }
    return std::nullopt;
  };
  const bool shift = ImGui::GetIO().KeyShift;
  if (hovered && !onRuler && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && channel) {
    if (std::optional<size_t> k = keyAt(mouse)) {
      auto it = std::find(ui.selectedKeys.begin(), ui.selectedKeys.end(), *k);
      if (shift && it != ui.selectedKeys.end())
        ui.selectedKeys.erase(it);
      else if (shift)
        ui.selectedKeys.push_back(*k);
      else if (it == ui.selectedKeys.end())
        ui.selectedKeys = {*k};
      ui.draggingKeys = !ui.selectedKeys.empty();
      ui.keyDragStartX = mouse.x;
      ui.keyDragStartY = mouse.y;
    } else if (!shift) {
      ui.selectedKeys.clear();
    }
  }
  // The drag's offset, snapped as the document will snap it: the first selected key lands on a
  // whole frame.
  double dragDt = 0.0, dragDv = 0.0;
  if (ui.draggingKeys && channel && !ui.selectedKeys.empty()) {
    const size_t first = *std::min_element(ui.selectedKeys.begin(), ui.selectedKeys.end());
    const double t0 = channel->curve.keys[first].time;
    const double rawDt = (mouse.x - ui.keyDragStartX) * view.timePerPixel();
    dragDt = std::round((t0 + rawDt) * scene.fps) / scene.fps - t0;
    dragDv = -(mouse.y - ui.keyDragStartY) * view.valuePerPixel();
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      ui.draggingKeys = false;
      const bool moved =
          std::abs(mouse.x - ui.keyDragStartX) + std::abs(mouse.y - ui.keyDragStartY) > 2.0f;
      if (moved && (dragDt != 0.0 || dragDv != 0.0)) {
        std::vector<double> times;
        for (size_t k : ui.selectedKeys) times.push_back(channel->curve.keys[k].time + dragDt);
        const ChannelTarget target = channel->target;
        if (Status st = document_.moveKeys(target, ui.selectedKeys, dragDt, dragDv, true); !st) {
          report(st);
        } else if (const Channel* after = document_.scene().findChannel(target)) {
          // Keys may have traded places: select the moved ones by their new times.
          ui.selectedKeys.clear();
          for (size_t k = 0; k < after->curve.keys.size(); ++k)
            for (double t : times)
              if (std::abs(after->curve.keys[k].time - t) < 1e-9) ui.selectedKeys.push_back(k);
        }
        channel = document_.scene().findChannel(target);
      }
      dragDt = dragDv = 0.0;
    }
  }
  if (hovered && channel && !ui.selectedKeys.empty() &&
      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Delete), false)) {
    report(document_.deleteKeys(channel->target, ui.selectedKeys));
    ui.selectedKeys.clear();
    channel = ui.selectedChannel ? document_.scene().findChannel(*ui.selectedChannel) : nullptr;
  }

  // The curve and its keys.
  if (channel) {
    std::vector<ImVec2> points;
    const int samples = std::max(2, int(view.size.x / 2.0f));
    for (int i = 0; i <= samples; ++i) {
      const double t = view.t0 + (view.t1 - view.t0) * i / samples;
      points.push_back(ImVec2(view.x(t), view.y(evaluateCurve(channel->curve, t))));
    }
    draw->AddPolyline(points.data(), int(points.size()), IM_COL32(120, 200, 255, 255), 0, 1.5f);
    for (size_t k = 0; k < channel->curve.keys.size(); ++k) {
      const Key& key = channel->curve.keys[k];
      const bool selected =
          std::find(ui.selectedKeys.begin(), ui.selectedKeys.end(), k) != ui.selectedKeys.end();
      const double t = key.time + (selected ? dragDt : 0.0);
      const double v = key.value + (selected ? dragDv : 0.0);
      draw->AddCircleFilled(ImVec2(view.x(t), view.y(v)), kKeyRadius,
                            selected ? IM_COL32(255, 170, 40, 255) : IM_COL32(230, 230, 235, 255));
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.3g", view.v1);
    draw->AddText(ImVec2(view.origin.x + 2.0f, view.origin.y), IM_COL32(150, 150, 160, 255), text);
    std::snprintf(text, sizeof text, "%.3g", view.v0);
    draw->AddText(ImVec2(view.origin.x + 2.0f, view.origin.y + view.size.y - 14.0f),
                  IM_COL32(150, 150, 160, 255), text);
  }
  // Playhead.
  const float px = view.x(document_.time());
  draw->AddLine(ImVec2(px, origin.y), ImVec2(px, origin.y + size.y), IM_COL32(255, 80, 60, 255),
                2.0f);
}

}  // namespace mimic
