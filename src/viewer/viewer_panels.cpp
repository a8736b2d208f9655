// The viewer's panels: menu (File, Edit, View), Actions, Face (age, wrinkles, overlays), status
// line, frame-time overlay, and the popups (file path, unsaved changes).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>

#include <imgui.h>

#include "mimic/viewer/viewer.h"
#include "mimic/viewer/viewer_keys.h"
#include "mimic/viewer/viewer_transfer.h"
#include "viewer_ui.h"

namespace mimic {

namespace {

constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse |
                                         ImGuiWindowFlags_NoSavedSettings;

void placeWindow(float x, float y, float w, float h) {
  ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_Always);
}

// "zygomatic_major_l" under the muscle "zygomatic_major" shows as "l"; others show whole.
std::string shortLabel(const FacialAction& a) {
  if (a.id.size() > a.muscle.size() + 1 && a.id.compare(0, a.muscle.size(), a.muscle) == 0)
    return a.id.substr(a.muscle.size() + 1);
  return a.id;
}

}  // namespace

void Viewer::drawMenu() {
  if (!ImGui::BeginMainMenuBar()) return;
  Ui& ui = *ui_;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open...", "Ctrl+O")) {
      ui.fileAction = Ui::FileAction::Open;
      ui.openFileDialog = true;
    }
    drawRecentMenu();
    if (ImGui::MenuItem("Save", "Ctrl+S")) {
      if (document_.path().empty()) {
        ui.fileAction = Ui::FileAction::SaveAs;
        ui.openFileDialog = true;
      } else {
        (void)saveScene();
      }
    }
    if (ImGui::MenuItem("Save as...")) {
      ui.fileAction = Ui::FileAction::SaveAs;
      ui.openFileDialog = true;
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Transfer to a new face...", nullptr, transfer_->isOpen()))
      transfer_->setOpen(!transfer_->isOpen());
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) requestQuit();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo = "Undo " + document_.undoLabel();
    const std::string redo = "Redo " + document_.redoLabel();
    if (transfer_->placing()) {
      const TransferSession& ts = *transfer_->session();
      if (ImGui::MenuItem("Undo placement", "Ctrl+Z", false, ts.canUndo())) Viewer::undo();
      if (ImGui::MenuItem("Redo placement", "Ctrl+Shift+Z", false, ts.canRedo())) Viewer::redo();
    } else {
      if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, document_.canUndo())) Viewer::undo();
      if (ImGui::MenuItem(redo.c_str(), "Ctrl+Shift+Z", false, document_.canRedo())) Viewer::redo();
    }
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Wrinkle isolines", nullptr, &overlays_.wrinkles);
    ImGui::MenuItem("Characteristic points", nullptr, &overlays_.points);
    ImGui::MenuItem("Sprung mesh wireframe", nullptr, &overlays_.wireframe);
    ImGui::MenuItem("Frame times", nullptr, &overlays_.timings);
    ImGui::MenuItem("Muscle attachments", nullptr, &overlays_.muscles);
    ImGui::MenuItem("Muscle forces", nullptr, &overlays_.forces);
    ImGui::MenuItem("Fitted cylinder", nullptr, &overlays_.cylinder);
    if (ImGui::MenuItem("Edit mask", nullptr, maskEditor_.editing))
      setMaskEditing(!maskEditor_.editing);
    ImGui::Separator();
    devices_->drawMenuItems();
    ImGui::Separator();
    if (ImGui::MenuItem("Frame all", "F")) frameAll();
    ImGui::EndMenu();
  }
  const std::string title =
      (document_.path().empty() ? std::string("untitled") : document_.path().filename().string()) +
      (document_.isDirty() ? " *" : "");
  ImGui::SameLine(ImGui::GetWindowWidth() - ImGui::CalcTextSize(title.c_str()).x - 12.0f);
  ImGui::TextUnformatted(title.c_str());
  ImGui::EndMainMenuBar();
}

void Viewer::drawActionsPanel() {
  Ui& ui = *ui_;
  placeWindow(0.0f, layout_.menuHeight, layout_.leftWidth, float(layout_.viewportHeight));
  ImGui::Begin("Actions", nullptr, kPanelFlags);
  ImGui::TextUnformatted("Presets");
  const WrinkleMask& mask = document_.mask();
  for (size_t i = 0; i < mask.expressions.size(); ++i) {
    if (i % 3 != 0) ImGui::SameLine();
    if (ImGui::Button(mask.expressions[i].id.c_str()))
      report(document_.applyPreset(mask.expressions[i].id));
  }
  ImGui::Checkbox("Link left/right", &ui.linkSides);
  ImGui::Separator();
  // Grouped by muscle, in the mask's order of first appearance.
  std::vector<std::string> muscles;
  for (const FacialAction& a : mask.actions)
    if (std::find(muscles.begin(), muscles.end(), a.muscle) == muscles.end())
      muscles.push_back(a.muscle);
  ImGui::PushItemWidth(-90.0f);
  for (const std::string& muscle : muscles) {
    ImGui::SetNextItemOpen(true, ImGuiCond_Once);
    if (!ImGui::TreeNode(muscle.c_str())) continue;
    for (size_t i = 0; i < mask.actions.size(); ++i) {
      const FacialAction& a = mask.actions[i];
      if (a.muscle != muscle) continue;
      double value = document_.pose().amplitudes[i];
      const std::string key = "action:" + a.id;
      const std::string label = shortLabel(a) + "##" + a.id;
      const double lo = 0.0, hi = kMaxActionAmplitude;
      devices_->beforeSlider();
      const bool changed =
          ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &value, &lo, &hi, "%.2f");
      if (ImGui::IsItemActivated()) ui.sliderDrag.clear();
      if (changed) {
        report(document_.setAmplitude(a.id, value, ui.linkSides, ui.sliderDrag == key));
        ui.sliderDrag = key;
      }
      if (ImGui::IsItemDeactivated()) ui.sliderDrag.clear();
      if (ImGui::IsItemHovered() && !a.facs.empty()) ImGui::SetTooltip("%s", a.facs.c_str());
      devices_->sliderHook(key, lo, hi);
    }
    ImGui::TreePop();
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

void Viewer::drawFacePanel() {
  Ui& ui = *ui_;
  placeWindow(float(layout_.viewportX + layout_.viewportWidth), layout_.menuHeight,
              layout_.rightWidth, float(layout_.viewportHeight) - maskPanelHeight());
  ImGui::Begin("Face", nullptr, kPanelFlags);
  double age = document_.pose().age;
  const double ageLo = 0.0, ageHi = 100.0;
  ImGui::PushItemWidth(-60.0f);
  devices_->beforeSlider();
  const bool ageChanged =
      ImGui::SliderScalar("Age", ImGuiDataType_Double, &age, &ageLo, &ageHi, "%.0f years");
  if (ImGui::IsItemActivated()) ui.sliderDrag.clear();
  if (ageChanged) {
    report(document_.setAge(age, ui.sliderDrag == "age"));
    ui.sliderDrag = "age";
  }
  if (ImGui::IsItemDeactivated()) ui.sliderDrag.clear();
  devices_->sliderHook("age", ageLo, ageHi);
  ImGui::PopItemWidth();
  ImGui::Separator();
  ImGui::TextUnformatted("Overlays");
  ImGui::Checkbox("Isolines", &overlays_.wrinkles);
  ImGui::SameLine();
  ImGui::Checkbox("Points", &overlays_.points);
  ImGui::Checkbox("Wireframe", &overlays_.wireframe);
  ImGui::SameLine();
  ImGui::Checkbox("Times", &overlays_.timings);
  ImGui::Checkbox("Muscles", &overlays_.muscles);
  ImGui::SameLine();
  ImGui::Checkbox("Forces", &overlays_.forces);
  ImGui::SameLine();
  ImGui::Checkbox("Cylinder", &overlays_.cylinder);
  ImGui::Separator();
  ImGui::TextUnformatted("Wrinkles (emphasis)");
  const WrinkleMask& mask = document_.mask();
  const std::vector<double>& depth = lastBulgeDepth_;
  ImGui::PushItemWidth(-1.0f);
  for (size_t w = 0; w < mask.wrinkles.size(); ++w) {
    const Wrinkle& wr = mask.wrinkles[w];
    ImGui::PushID(int(w));
    const ImVec4 colour = [&] {
      const glm::vec3 c = paletteColor(w);
      return ImVec4(c.x, c.y, c.z, 1.0f);
    }();
    ImGui::ColorButton("##colour", colour, ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
    ImGui::SameLine();
    char label[160];
    std::snprintf(label, sizeof label, "%s  %.2f mm", wr.id.c_str(),
                  w < depth.size() ? depth[w] : 0.0);
    if (ImGui::Selectable(label, int(w) == selectedWrinkle_))
      selectWrinkle(int(w) == selectedWrinkle_ ? -1 : int(w));
    if (int(w) == selectedWrinkle_) {
      double e = document_.pose().emphasis[w];
      const double lo = 0.0, hi = 3.0;
      const std::string key = "emphasis:" + wr.id;
      devices_->beforeSlider();
      const bool changed =
          ImGui::SliderScalar("##emphasis", ImGuiDataType_Double, &e, &lo, &hi, "emphasis %.2f");
      if (ImGui::IsItemActivated()) ui.sliderDrag.clear();
      if (changed) {
        report(document_.setEmphasis(wr.id, e, ui.sliderDrag == key));
        ui.sliderDrag = key;
      }
      if (ImGui::IsItemDeactivated()) ui.sliderDrag.clear();
      devices_->sliderHook(key, lo, hi);
    }
    ImGui::PopID();
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

void Viewer::drawStatusLine() {
  const ImGuiIO& io = ImGui::GetIO();
  placeWindow(0.0f, io.DisplaySize.y - kStatusHeight, io.DisplaySize.x, kStatusHeight);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8.0f, 4.0f));
  ImGui::Begin("##status", nullptr,
               kPanelFlags | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  if (status_.empty())
    ImGui::TextDisabled("Ready. LMB orbit, MMB or Shift+LMB pan, wheel zoom, F frame all");
  else if (statusError_)
    ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", status_.c_str());
  else
    ImGui::TextUnformatted(status_.c_str());
  ImGui::End();
  ImGui::PopStyleVar();
}

void Viewer::drawTimingsOverlay() {
  ImGui::SetNextWindowPos(ImVec2(float(layout_.viewportX) + 8.0f, float(layout_.viewportY) + 8.0f),
                          ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.55f);
  ImGui::Begin("##timings", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
  const ViewerFrameStats& s = stats_;
  if (timelineMode_)
    ImGui::Text("frame %d of the scene (%d warm-up)", document_.frame(), result_.warmupFrames);
  else
    ImGui::TextUnformatted("live pose");
  ImGui::Text("simulation %6.1f ms (%d substeps)", s.simulationMs, s.substeps);
  ImGui::Text("bulge      %6.1f ms", s.bulgeMs);
  ImGui::Text("normals    %6.1f ms", s.normalsMs);
  ImGui::Text("draw (GPU) %6.1f ms", s.drawMs);
  ImGui::Text("ui         %6.1f ms", s.uiMs);
  const int dropped = s.playbackAdvanced - s.playbackShown;
  if (timelineMode_ && playing_ && dropped > 0)
    ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.3f, 1.0f),
                       "playback in real time: %d of %d frames dropped", dropped,
                       s.playbackAdvanced);
  else if (timelineMode_ && playing_)
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1.0f), "playback in real time, every frame shown");
  else if (!timelineMode_ && (s.behind || s.realTimeRatio < 0.98))
    ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), "skin behind: %.0f%% of real time",
                       100.0 * s.realTimeRatio);
  else
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1.0f), "real time");
  if (s.unstable) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "substep limit hit");
  ImGui::End();
}

void Viewer::drawPopups() {
  Ui& ui = *ui_;
  if (ui.openFileDialog) {
    const std::string current = document_.path().string();
    std::snprintf(ui.pathBuffer.data(), ui.pathBuffer.size(), "%s", current.c_str());
    ImGui::OpenPopup("Scene file");
    ui.openFileDialog = false;
  }
  if (ImGui::BeginPopupModal("Scene file", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted(ui.fileAction == Ui::FileAction::Open ? "Open scene" : "Save scene as");
    ImGui::SetNextItemWidth(420.0f);
    // The path is what the dialog is for: it takes the keyboard when the dialog opens.
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool enter = ImGui::InputText("##path", ui.pathBuffer.data(), ui.pathBuffer.size(),
                                        ImGuiInputTextFlags_EnterReturnsTrue);
    if (ImGui::Button("OK") || enter) {
      const std::filesystem::path path(ui.pathBuffer.data());
      if (ui.fileAction == Ui::FileAction::Open)
        (void)openScene(path);
      else
        (void)saveSceneAs(path);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  drawRecoveryPopup();
  if (ui.confirmQuit) {
    ImGui::OpenPopup("Unsaved changes");
    ui.confirmQuit = false;
  }
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s has unsaved changes.", document_.path().empty()
                                               ? "The scene"
                                               : document_.path().filename().string().c_str());
    if (ImGui::Button("Save and quit")) {
      if (document_.path().empty()) {
        ui.fileAction = Ui::FileAction::SaveAs;
        ui.openFileDialog = true;
      } else if (saveScene()) {
        quit_ = true;
      }
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Quit without saving")) {
      quit_ = true;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void Viewer::handleShortcuts() {
  // Space and the other plain keys are the keymap's (ViewerDevices::handleKeys).
  if (ImGui::GetIO().WantTextInput) return;
  const std::optional<std::string> command = pressedShortcut(hid::ShortcutScope::Global);
  if (!command) return;
  if (*command == "undo") {
    undo();
  } else if (*command == "redo") {
    redo();
  } else if (*command == "save") {
    if (document_.path().empty()) {
      ui_->fileAction = Ui::FileAction::SaveAs;
      ui_->openFileDialog = true;
    } else {
      (void)saveScene();
    }
  } else if (*command == "open") {
    ui_->fileAction = Ui::FileAction::Open;
    ui_->openFileDialog = true;
  } else if (*command == "quit") {
    requestQuit();
  }
}

}  // namespace mimic
