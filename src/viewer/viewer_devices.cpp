// The viewer's device glue: DeviceManager and virtual dial box -> LiveInput -> the document.
#include "mimic/viewer/viewer_devices.h"
#include "mimic/viewer/viewer_keys.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "mimic/hid/device_manager.h"
#include "mimic/viewer/viewer.h"

namespace mimic {

struct ViewerDevices::Manager {
  std::unique_ptr<hid::DeviceManager> manager;
};

namespace {

std::vector<std::filesystem::path> defaultFolders(const std::filesystem::path& user) {
  std::vector<std::filesystem::path> folders;
#ifdef MIMIC_DATA_DIR
  folders.push_back(std::filesystem::path(MIMIC_DATA_DIR) / "devices");
#endif
  if (!user.empty()) folders.push_back(user);
  return folders;
}

bool looksLikeProblem(const std::string& m) {
  for (const char* w : {"denied", "udev", "could not", "cannot", "error", "ignored", "without"})
    if (m.find(w) != std::string::npos) return true;
  return false;
}

}  // namespace

ViewerDevices::ViewerDevices(hid::LiveInput input) : input_(std::move(input)) {}
ViewerDevices::~ViewerDevices() = default;

Expected<std::unique_ptr<ViewerDevices>> ViewerDevices::create(const ViewerDeviceOptions& options) {
  hid::LiveInputOptions lo;
  lo.userFolder = options.userFolder ? *options.userFolder : hid::userProfileFolder();
  lo.profileFolders =
      options.profileFolders.empty() ? defaultFolders(lo.userFolder) : options.profileFolders;
  Expected<hid::LiveInput> input = hid::LiveInput::create(lo);
  if (!input) return input.error();
  std::unique_ptr<ViewerDevices> d(new ViewerDevices(std::move(*input)));
  std::string problem;
  d->keymap_ =
      hid::Keymap::load(options.keymapFile ? *options.keymapFile : hid::userKeymapPath(), &problem);
  Expected<hid::Profile> builtIn = hid::VirtualDialBox::builtInProfile();
  if (!builtIn) return builtIn.error();
  if (Status st = d->input_.attach(hid::VirtualDialBox::key(), hid::VirtualDialBox::name(),
                                   hid::VirtualDialBox::descriptorBytes(),
                                   hid::VirtualDialBox::identity(), &*builtIn);
      !st)
    return st.error();
  if (options.liveDevices) {
    hid::DeviceManager::Options mo;
    mo.profileFolders = lo.profileFolders;
    mo.backend = options.hidBackend;
    mo.decode = false;  // LiveInput decodes and maps each report (with the document's values)
    Expected<std::unique_ptr<hid::DeviceManager>> m = hid::DeviceManager::create(mo);
    if (m) {
      d->manager_ = std::make_unique<Manager>();
      d->manager_->manager = std::move(*m);
    }
  }
  return d;
}

const hid::DeviceManager* ViewerDevices::manager() const {
  return manager_ ? manager_->manager.get() : nullptr;
}

void ViewerDevices::pollManager(Viewer& viewer, double elapsed) {
  if (!manager_) return;
  hid::DeviceManager& m = *manager_->manager;
  const hid::ManagerFrame frame = m.poll(elapsed);
  for (const std::string& msg : frame.messages) viewer.setStatus(msg, looksLikeProblem(msg));
  const std::vector<hid::DeviceInfo> open = m.openDevices();
  std::vector<std::string> present;
  for (const hid::DeviceInfo& info : open) {
    const std::string key = hid::deviceKey(info.identity, info.path);
    present.push_back(key);
    if (input_.attached(key)) continue;
    // The manager has read and parsed the descriptor already; the panel shows its controls.
    const hid::ReportDescriptor* desc = m.descriptorFor(key);
    if (!desc) continue;
    Status st =
        input_.attach(key, info.product.empty() ? info.path : info.product, *desc, info.identity);
    if (!st) viewer.setStatus(st.error().message, true);
    if (input_.attached(key)) managed_.push_back(key);
  }
  for (const auto& r : m.lastRawReports()) input_.report(r.key, r.bytes, r.microseconds);
  for (auto it = managed_.begin(); it != managed_.end();) {
    if (std::find(present.begin(), present.end(), *it) == present.end()) {
      input_.detach(*it);
      it = managed_.erase(it);
    } else {
      ++it;
    }
  }
}

Status ViewerDevices::replay(const hid::HidRecording& recording, const std::string& name) {
  hid::DeviceIdentity id;
  id.vendor = recording.vendor;
  id.product = recording.product;
  Expected<hid::ReportDescriptor> desc = hid::parseReportDescriptor(recording.descriptor);
  if (!desc) return Error{name + ": descriptor: " + desc.error().message};
  if (!desc->collections.empty()) {
    id.usagePage = hid::usagePage(desc->collections[0].usage);
    id.usage = hid::usageId(desc->collections[0].usage);
  }
  const std::string key = "replay:" + name;
  Status st =
      input_.attach(key, recording.name.empty() ? name : recording.name, recording.descriptor, id);
  if (!input_.attached(key)) return st;
  replayClock_ = 0.0;
  for (const hid::HidEvent& e : recording.events) replay_.push_back({key, e.microseconds, e.bytes});
  return st;
}

void ViewerDevices::update(Viewer& viewer, double elapsed) {
  ViewerDocument& doc = viewer.document();
  clockUs_ += uint64_t(std::max(0.0, elapsed) * 1e6);
  sinceLastChange_ += std::max(0.0, elapsed);
  pollManager(viewer, elapsed);
  for (std::vector<uint8_t>& r : box_.takeReports())
    input_.report(hid::VirtualDialBox::key(), r, clockUs_);
  replayClock_ += std::max(0.0, elapsed);
  while (!replay_.empty() && double(replay_.front().microseconds) * 1e-6 <= replayClock_) {
    input_.report(replay_.front().key, replay_.front().bytes, replay_.front().microseconds);
    replay_.pop_front();
  }
  if (input_.recording() && !viewer.playing()) stopRecording(viewer);

  hid::LiveState state;
  state.value = [&doc](const std::string& t) -> std::optional<double> {
    const std::optional<ChannelTarget> ct = channelTargetFromString(t);
    if (!ct || !doc.validateTarget(*ct)) return std::nullopt;
    return doc.poseValue(*ct);
  };
  state.frame = doc.frame();
  state.frameStart = doc.scene().frameStart;
  state.frameEnd = doc.scene().frameEnd;
  state.time = doc.time();
  state.playing = viewer.playing();
  const hid::LiveFrame frame = input_.update(state, elapsed);
  for (const std::string& m : frame.messages) viewer.setStatus(m, m.rfind("learn: ", 0) == 0);
  for (const hid::ParameterChange& c : frame.changes) applyChange(viewer, c);
  for (const std::string& c : frame.commands) (void)runCommand(viewer, c);
}

void ViewerDevices::applyChange(Viewer& viewer, const hid::ParameterChange& c) {
  ViewerDocument& doc = viewer.document();
  if (c.target == "playhead") {
    const Scene& s = doc.scene();
    const int f = std::clamp(int(std::lround(c.value)), s.frameStart, s.frameEnd);
    if (f != doc.frame()) doc.setFrame(f);
    return;
  }
  const std::optional<ChannelTarget> t = channelTargetFromString(c.target);
  if (!t) return;
  Status st;
  if (input_.recording()) {
    st = doc.previewValue(*t, c.value);
  } else {
    // One knob turned without a pause is one undo entry.
    const bool continuing = lastTarget_ == c.target && sinceLastChange_ < 1.0;
    switch (t->kind) {
      case ChannelKind::Action:
        st = doc.setAmplitude(t->id, std::clamp(c.value, 0.0, kMaxActionAmplitude), false,
                              continuing);
        break;
      case ChannelKind::Age:
        st = doc.setAge(std::clamp(c.value, 0.0, kMaxViewerAge), continuing);
        break;
      case ChannelKind::Emphasis:
        st = doc.setEmphasis(t->id, std::clamp(c.value, 0.0, kMaxViewerEmphasis), continuing);
        break;
    }
  }
  lastTarget_ = c.target;
  sinceLastChange_ = 0.0;
  if (!st) viewer.setStatus(c.target + ": " + st.error().message, true);
}

Status ViewerDevices::runCommand(Viewer& viewer, const std::string& command) {
  ViewerDocument& doc = viewer.document();
  Status st;
  if (command == "play_pause") {
    viewer.setPlaying(!viewer.playing());
  } else if (command == "key_pose") {
    st = doc.keyChanged();
    if (st) viewer.setStatus(doc.undoLabel(), false);
  } else if (command == "record") {
    if (input_.recording())
      stopRecording(viewer);
    else
      startRecording(viewer);
  } else if (command.rfind("preset:", 0) == 0) {
    st = doc.applyPreset(command.substr(7));
  } else if (command.rfind("step:", 0) == 0) {
    viewer.stepFrame(std::atoi(command.c_str() + 5));
  } else if (command == "next_bank" || command == "previous_bank" ||
             command.rfind("bank:", 0) == 0) {
    input_.switchBank(command);
  } else if (command == "learn_mode") {
    setLearnMode(viewer, !learnMode_);
  } else if (command == "cancel_learn") {
    if (input_.learning()) {
      input_.cancelLearn();
      viewer.setStatus("learn cancelled", false);
    }
  } else {
    st = Error{"unknown command '" + command + "'"};
  }
  if (!st) viewer.setStatus(command + ": " + st.error().message, true);
  return st;
}

void ViewerDevices::startRecording(Viewer& viewer) {
  input_.startTake();
  poseBeforeTake_ = viewer.document().pose();
  viewer.setPlaying(true);
  viewer.setStatus("recording: move a control; record again (or stop playback) ends the take",
                   false);
}

void ViewerDevices::stopRecording(Viewer& viewer) {
  ViewerDocument& doc = viewer.document();
  hid::TakeOptions o;
  o.punchInSeconds = 1.0 / doc.scene().fps;
  std::unique_ptr<hid::SceneTake> take = input_.finishTake(o);
  viewer.setPlaying(false);
  if (!take) {
    viewer.setStatus("take ended: no control moved while playing", false);
    return;
  }
  Scene copy = doc.scene();
  Status st = take->apply(copy);
  if (st) st = doc.applyTake(std::move(copy.channels), poseBeforeTake_, take->label());
  if (!st)
    viewer.setStatus(st.error().message, true);
  else
    viewer.setStatus(take->label(), false);
}

void ViewerDevices::handleKeys(Viewer& viewer) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  for (const auto& [chord, command] : keymap_.bindings()) {
    // Escape must reach learn mode even while a slider holds the keyboard.
    if (io.WantCaptureKeyboard && chord.key != "Escape") continue;
    if (chordPressed(chord, chord.key == "Left" || chord.key == "Right"))
      (void)runCommand(viewer, command);
  }
}

void ViewerDevices::setLearnMode(Viewer& viewer, bool on) {
  if (on == learnMode_) return;
  learnMode_ = on;
  if (!on && input_.learning()) input_.cancelLearn();
  viewer.setStatus(
      on ? "learn mode: click a slider, then move a control (L again: done)" : "learn mode off",
      false);
}

std::optional<ViewerDevices::SliderRect> ViewerDevices::sliderRect(
    const std::string& target) const {
  const auto it = sliderRects_.find(target);
  if (it == sliderRects_.end() || it->second.first != sliderFrame_) return std::nullopt;
  return it->second.second;
}

void ViewerDevices::beforeSlider() {
  // Disabled, so that learn mode's click arms the slider without setting its value.
  sliderDisabled_ = learnMode_;
  if (sliderDisabled_) ImGui::BeginDisabled();
}

void ViewerDevices::sliderHook(const std::string& target, double lo, double hi) {
  if (sliderDisabled_) {
    ImGui::EndDisabled();
    sliderDisabled_ = false;
  }
  // The slider's frame: the item's rectangle less the label on its right (the item width is
  // still the one the slider was drawn with).
  const ImVec2 a = ImGui::GetItemRectMin(),
               b(std::min(ImGui::GetItemRectMax().x, a.x + ImGui::CalcItemWidth()),
                 ImGui::GetItemRectMax().y);
  sliderFrame_ = ImGui::GetFrameCount();
  sliderRects_[target] = {sliderFrame_, {{a.x, a.y}, {b.x, b.y}}};
  ImDrawList* draw = ImGui::GetWindowDrawList();
  if (learnMode_) {
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
      draw->AddRect(a, b, IM_COL32(255, 200, 40, 140), 0.0f, 0, 1.0f);
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) input_.beginLearn(target);
    }
  } else {
    const std::string id = "learn##" + target;
    if (ImGui::BeginPopupContextItem(id.c_str())) {
      if (ImGui::MenuItem("Learn control")) input_.beginLearn(target);
      ImGui::EndPopup();
    }
  }
  if (input_.learning() && *input_.learning() == target)
    draw->AddRect(a, b, IM_COL32(255, 200, 40, 255), 0.0f, 0, 2.0f);
  // Soft takeover: where an absolute knob points while it waits to catch the value.
  for (const hid::Mapper::KnobState& k : input_.knobsFor(target)) {
    if (k.engaged || hi <= lo) continue;
    const float t = float(std::clamp((k.knob - lo) / (hi - lo), 0.0, 1.0));
    const float x = a.x + t * (b.x - a.x);
    draw->AddTriangleFilled(ImVec2(x - 5.0f, a.y), ImVec2(x + 5.0f, a.y), ImVec2(x, a.y + 6.0f),
                            IM_COL32(90, 200, 255, 255));
    draw->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), IM_COL32(90, 200, 255, 200), 1.5f);
  }
}

void ViewerDevices::drawMenuItems() {
  ImGui::MenuItem("Devices", nullptr, &showDevices);
  ImGui::MenuItem("Virtual dial box", nullptr, &showDialBox);
}

void ViewerDevices::drawPanels(Viewer& viewer) {
  if (showDevices) drawDevicesPanel(viewer);
  if (showDialBox) drawDialBox(viewer);
}

void ViewerDevices::drawDevicesPanel(Viewer& viewer) {
  const ViewerLayout& l = viewer.layout();
  ImGui::SetNextWindowPos(
      ImVec2(float(l.viewportX + l.viewportWidth) - 388.0f, float(l.viewportY) + 8.0f),
      ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(380.0f, 270.0f), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Devices", &showDevices, ImGuiWindowFlags_NoSavedSettings)) {
    ImGui::End();
    return;
  }
  bool mode = learnMode_;
  if (ImGui::Checkbox("Learn mode", &mode)) setLearnMode(viewer, mode);
  ImGui::SameLine();
  if (input_.learning()) {
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.2f, 1.0f), "Learn %s: move a control (Esc cancels)",
                       input_.learning()->c_str());
  } else if (learnMode_) {
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.2f, 1.0f), "click a slider to learn");
  } else {
    ImGui::TextDisabled("(or right-click a slider: Learn control)");
  }
  if (ImGui::Button(input_.recording() ? "Stop take" : "Record"))
    (void)runCommand(viewer, "record");
  ImGui::SameLine();
  ImGui::TextUnformatted(input_.recording() ? "recording"
                                            : (manager_ ? "hidraw live" : "no hidraw"));
  for (const hid::LiveDeviceView& d : input_.devices()) {
    ImGui::Separator();
    ImGui::Text("%s", d.name.c_str());
    ImGui::TextDisabled("%s  profile: %s", d.key.c_str(),
                        d.profile.empty() ? "none" : d.profile.c_str());
    if (d.bankCount > 0)
      ImGui::Text("bank %zu/%zu: %s", d.bankIndex + 1, d.bankCount, d.bank.c_str());
    const std::string table = "##controls" + d.key;
    if (ImGui::BeginTable(table.c_str(), 3,
                          ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
      for (const hid::LiveControlView& c : d.controls) {
        if (!c.seen && c.bound.empty()) continue;  // keep the list to what matters
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(c.name.c_str());
        ImGui::TableNextColumn();
        if (c.kind == hid::ControlKind::Relative)
          ImGui::Text("%+.0f", c.value);
        else if (c.kind == hid::ControlKind::Button)
          ImGui::TextUnformatted(c.value > 0.5 ? "down" : "up");
        else
          ImGui::ProgressBar(float(c.value), ImVec2(60.0f, 0.0f));
        ImGui::TableNextColumn();
        ImGui::TextDisabled("%s", c.bound.empty() ? "-" : c.bound.c_str());
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

void ViewerDevices::drawDialBox(Viewer& viewer) {
  const ViewerLayout& l = viewer.layout();
  ImGui::SetNextWindowPos(
      ImVec2(float(l.viewportX) + 8.0f, float(l.viewportY + l.viewportHeight) - 218.0f),
      ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(480.0f, 210.0f), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Virtual dial box", &showDialBox, ImGuiWindowFlags_NoSavedSettings)) {
    ImGui::End();
    return;
  }
  std::vector<hid::LiveDeviceView> views = input_.devices();
  const hid::LiveDeviceView* box = nullptr;
  for (const auto& v : views)
    if (v.key == hid::VirtualDialBox::key()) box = &v;
  auto boundOf = [&](const std::string& control) -> std::string {
    if (box)
      for (const auto& c : box->controls)
        if (c.name == control) return c.bound;
    return "";
  };
  auto shortTarget = [](std::string t, size_t n) {
    for (const char* p : {"action:", "command:", "emphasis:", "preset:"})
      if (t.rfind(p, 0) == 0) t = t.substr(std::string(p).size());
    return t.size() > n ? t.substr(0, n) : t;
  };
  ImDrawList* draw = ImGui::GetWindowDrawList();
  constexpr float kSize = 40.0f;
  for (int k = 0; k < hid::kVirtualKnobs; ++k) {
    if (k % 8 != 0) ImGui::SameLine();
    ImGui::BeginGroup();
    const std::string control = k == 0 ? "Dial" : "Dial #" + std::to_string(k + 1);
    ImGui::PushID(k);
    const ImVec2 p = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("knob", ImVec2(kSize, kSize));
    // Drag up (or the wheel) turns clockwise: 4 pixels a detent.
    if (ImGui::IsItemActive()) {
      knobDrag_[k] -= ImGui::GetIO().MouseDelta.y;
      const int d = int(knobDrag_[k] / 4.0f);
      if (d != 0) {
        box_.turn(k, d);
        knobDrag_[k] -= 4.0f * float(d);
      }
    } else {
      knobDrag_[k] = 0.0f;
    }
    if (ImGui::IsItemHovered() && ImGui::GetIO().MouseWheel != 0.0f)
      box_.turn(k, int(std::lround(ImGui::GetIO().MouseWheel)));
    const ImVec2 c(p.x + kSize * 0.5f, p.y + kSize * 0.5f);
    const double turned = box ? box->controls[size_t(k)].value : 0.0;
    const float angle = float(turned * 0.26) - 1.5708f;
    draw->AddCircleFilled(
        c, kSize * 0.45f,
        ImGui::IsItemActive() ? IM_COL32(90, 90, 110, 255) : IM_COL32(60, 60, 70, 255));
    draw->AddCircle(c, kSize * 0.45f, IM_COL32(150, 150, 170, 255), 0, 1.5f);
    draw->AddLine(
        c, ImVec2(c.x + std::cos(angle) * kSize * 0.4f, c.y + std::sin(angle) * kSize * 0.4f),
        IM_COL32(255, 210, 90, 255), 2.5f);
    const std::string bound = boundOf(control);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s: %s", control.c_str(), bound.empty() ? "unbound" : bound.c_str());
    ImGui::TextDisabled("%s", bound.empty() ? "-" : shortTarget(bound, 6).c_str());
    ImGui::PopID();
    ImGui::EndGroup();
  }
  for (int f = 0; f < hid::kVirtualFaders; ++f) {
    if (f > 0) ImGui::SameLine();
    ImGui::BeginGroup();
    const std::string control = f == 0 ? "Slider" : "Slider #" + std::to_string(f + 1);
    ImGui::PushID(100 + f);
    int v = box_.fader(f);
    if (ImGui::VSliderInt("##fader", ImVec2(22.0f, 70.0f), &v, 0, 255, "")) box_.setFader(f, v);
    const std::string bound = boundOf(control);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s: %s", control.c_str(), bound.empty() ? "unbound" : bound.c_str());
    ImGui::TextDisabled("%s", bound.empty() ? "-" : shortTarget(bound, 3).c_str());
    ImGui::PopID();
    ImGui::EndGroup();
  }
  ImGui::SameLine();
  ImGui::BeginGroup();
  for (int b = 0; b < hid::kVirtualButtons; ++b) {
    if (b % 4 != 0) ImGui::SameLine();
    const std::string control = "Button " + std::to_string(b + 1);
    const std::string bound = boundOf(control);
    const std::string label = (bound.empty() ? std::to_string(b + 1) : shortTarget(bound, 9)) +
                              "##vb" + std::to_string(b);
    if (ImGui::Button(label.c_str(), ImVec2(74.0f, 30.0f))) box_.click(b);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s: %s", control.c_str(), bound.empty() ? "unbound" : bound.c_str());
  }
  ImGui::EndGroup();
  ImGui::End();
}

}  // namespace mimic
