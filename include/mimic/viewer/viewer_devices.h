#pragma once
// ViewerDevices: the viewer's glue to HID devices, keys and the virtual dial box. It owns a
// hid::LiveInput (live_input.h: sessions, learn mode, takes; all the device logic) and, when
// asked, a hid::DeviceManager (hidraw transport, hotplug), and each UI frame turns what they
// give into document edits and viewer commands:
//
//   devices -> LiveInput::update -> changes: action amplitudes, age, emphases (undoable
//              slider edits; a knob turned without a pause of a second merges into one entry),
//              the playhead; commands: play_pause, key_pose, record, preset:<id>, banks.
//   keys    -> the keymap (keymap.h) -> the same commands, plus step:<n> and cancel_learn.
//
// Recording: the record command arms a take and starts playback; while it plays, what the
// devices move is shown on the sliders (ViewerDocument::previewValue, no undo entry) and
// sampled into the take; record again, or playback stopping, ends it, and the key-reduced
// take lands in the document as one undo entry (ViewerDocument::applyTake).
//
// Arrivals, removals and open problems (a permission error names data/udev/70-mimic.rules)
// go to the status line; the viewer goes on. A device that vanishes is detached, its last
// reports applied.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "mimic/hid/hid_backend.h"
#include "mimic/hid/keymap.h"
#include "mimic/hid/live_input.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/virtual_device.h"
#include "mimic/util/expected.h"
#include "mimic/viewer/viewer_document.h"

namespace mimic {

class Viewer;
namespace hid {
class DeviceManager;
}

struct ViewerDeviceOptions {
  bool liveDevices = false;  // open hidraw devices (DeviceManager); scripts and tests do not
  // Profile folders in order; empty: the source tree's data/devices, then the user's folder.
  std::vector<std::filesystem::path> profileFolders;
  std::optional<std::filesystem::path> userFolder;  // learn mode's; default userProfileFolder()
  std::optional<std::filesystem::path> keymapFile;  // default userKeymapPath()
  // With liveDevices: the DeviceManager's OS calls (hid_backend.h); null: hidapi's. Tests
  // give a scripted one.
  std::shared_ptr<hid::HidBackend> hidBackend;
};

class ViewerDevices {
 public:
  static Expected<std::unique_ptr<ViewerDevices>> create(const ViewerDeviceOptions& options);
  ~ViewerDevices();

  // Once per UI frame, after playback advanced.
  void update(Viewer& viewer, double elapsed);
  // A command from a device, a key, a button or a script. An Error for an unknown command or
  // one the document refused (also shown on the status line).
  Status runCommand(Viewer& viewer, const std::string& command);

  // ImGui (inside Viewer::frame): keys, the panels, and the hooks around each slider:
  // beforeSlider() just before it, sliderHook() just after (its right-click "Learn control"
  // menu, learn mode's clicks, the learn highlight, soft-takeover markers).
  void handleKeys(Viewer& viewer);
  void drawPanels(Viewer& viewer);
  void beforeSlider();
  void sliderHook(const std::string& target, double lo, double hi);
  void drawMenuItems();

  // Learn mode as a mode, as a DAW's MIDI learn: while it is on the sliders change no value;
  // a left click on one arms learn for it (move a control and the binding is made), and the
  // mode stays on for the next slider until it is switched off (the learn_mode command, key
  // L by default; the Devices panel's checkbox). Switching it off cancels a learn that waits.
  bool learnMode() const { return learnMode_; }
  void setLearnMode(Viewer& viewer, bool on);

  // A slider's rectangle in window pixels in the last frame that drew sliders (none for one
  // that frame did not draw, such as a deselected wrinkle's emphasis); scripts click sliders
  // through it.
  struct SliderRect {
    glm::vec2 min{0.0f}, max{0.0f};
  };
  std::optional<SliderRect> sliderRect(const std::string& target) const;

  // A hid-recorder file fed in real time through the live path (attached as its own device).
  Status replay(const hid::HidRecording& recording, const std::string& name);
  bool replaying() const { return !replay_.empty(); }

  void startRecording(Viewer& viewer);
  void stopRecording(Viewer& viewer);
  bool recording() const { return input_.recording(); }

  hid::LiveInput& input() { return input_; }
  // The live devices' manager; null without liveDevices (or when hidapi could not start).
  const hid::DeviceManager* manager() const;
  hid::VirtualDialBox& dialBox() { return box_; }
  const hid::Keymap& keymap() const { return keymap_; }
  bool showDevices = false, showDialBox = false;

 private:
  explicit ViewerDevices(hid::LiveInput input);
  void pollManager(Viewer& viewer, double elapsed);
  void applyChange(Viewer& viewer, const hid::ParameterChange& change);
  void drawDevicesPanel(Viewer& viewer);
  void drawDialBox(Viewer& viewer);

  hid::LiveInput input_;
  hid::VirtualDialBox box_;
  hid::Keymap keymap_;
  struct Manager;
  std::unique_ptr<Manager> manager_;
  std::vector<std::string> managed_;  // keys attached from the manager
  struct Pending {
    std::string key;
    uint64_t microseconds;
    std::vector<uint8_t> bytes;
  };
  std::deque<Pending> replay_;
  double replayClock_ = 0.0;
  uint64_t clockUs_ = 0;
  Pose poseBeforeTake_;
  std::string lastTarget_;
  double sinceLastChange_ = 1e9;
  float knobDrag_[hid::kVirtualKnobs] = {};
  bool learnMode_ = false;
  bool sliderDisabled_ = false;  // beforeSlider() disabled the slider being drawn
  std::map<std::string, std::pair<int, SliderRect>> sliderRects_;  // ImGui frame, rectangle
  int sliderFrame_ = -1;                                           // the last one drawing
};

}  // namespace mimic
