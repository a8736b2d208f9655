#pragma once
// LiveInput: the glue between HID devices and an editor, with no window, no GL and no USB:
// raw input reports in (from the DeviceManager's queues, a hid-recorder file, synthetic
// events, the virtual dial box), edits out. The viewer calls update() once per UI frame and
// applies what comes back to its document; tests call it directly.
//
//   attach(key, descriptor, identity) -> a DeviceSession with the best profile for the
//                                         identity (profile folders in order; a fallback for
//                                         the virtual dial box), or none (decoded only)
//   report(key, bytes) / inject(key, control, raw)   the frame's input
//   update(state, seconds) -> LiveFrame  parameter changes (channel targets, "playhead") and
//                                         commands (play_pause, key_pose, record, preset:<id>)
//
// Values. Each frame every mapper first takes the document's current value of each target
// it binds (LiveState::value; the playhead as its frame) when the two differ, so a relative
// knob continues from a slider the user dragged, an undo or a preset, and an absolute knob
// with soft takeover must catch the new value before it moves it. A playhead is compared
// after rounding, so a slow jog accumulates fractions of a frame.
//
// Learn mode. beginLearn(target) waits for a control to move: a relative encoder that turns
// learnRelativeDetents in one direction, an absolute control that moves learnAbsoluteThreshold
// of its travel from where it was when learning began (so a noisy fader's jitter binds
// nothing), or, for a command target, a button press. An encoder becomes a relative binding,
// a knob or fader with end stops an absolute one with soft takeover over the target's range,
// a centred spring-return control (a shuttle ring, a stick) a rate binding. The binding
// replaces any other binding of that control in the device's top-level bindings and active
// bank and is written atomically to the device's profile in the user's folder (a copy of the
// shipped profile the first time, which then wins by identity), and the device's mapper is
// rebuilt with it. While learning waits, devices change nothing; cancelLearn() stops it.
//
// Takes. startTake() arms recording; from then on, while the state says the playhead plays,
// every channel target a device has moved in this take is sampled once per frame at the
// playhead's time with the value the device gave it (latch: a knob let go holds its value),
// and the document's values of those targets no longer feed the mappers (the channel under
// the playhead is being replaced). finishTake() returns the key-reduced SceneTake (take.h),
// or nullptr when nothing was recorded.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "mimic/hid/controls.h"
#include "mimic/hid/mapping.h"
#include "mimic/hid/take.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

struct LiveInputOptions {
  std::vector<std::filesystem::path> profileFolders;  // searched in order (data, then user)
  std::filesystem::path userFolder;                   // where learn mode saves; empty: nowhere
  double learnAbsoluteThreshold = 0.05;               // fraction of the travel, in (0, 1)
  double learnRelativeDetents = 2.0;                  // > 0
  Status validate() const;
};

// The document as the mappers see it this frame.
struct LiveState {
  // The current value of a channel target ("action:<id>", "age", "emphasis:<id>"); nullopt
  // for a target the document does not have.
  std::function<std::optional<double>(const std::string& target)> value;
  int frame = 0, frameStart = 0, frameEnd = 0;
  double time = 0.0;  // seconds at the playhead
  bool playing = false;
};

struct LearnResult {
  std::string device, control, target;
  BindingMode mode = BindingMode::Relative;
  bool rate = false;  // a centred control bound as a rate
  std::filesystem::path savedTo;
  std::string message;  // one line for the status line
};

struct LiveFrame {
  std::vector<ParameterChange> changes;  // in order, device by device
  std::vector<std::string> commands;
  std::vector<std::string> messages;  // one line each (errors too)
  std::optional<LearnResult> learned;
};

struct LiveControlView {
  std::string name;
  ControlKind kind = ControlKind::Button;
  double value = 0.0;  // button 0/1; absolute [0, 1]; relative: detents since attached
  int32_t raw = 0;
  bool seen = false;
  std::string bound;  // the targets of its active bindings, comma separated
};

struct LiveDeviceView {
  std::string key, name, profile;  // profile: its name, or empty
  std::string bank;                // the active bank's name (empty: no banks)
  size_t bankIndex = 0, bankCount = 0;
  size_t badReports = 0;
  std::vector<LiveControlView> controls;
  std::vector<Mapper::KnobState> knobs;
};

class LiveInput {
 public:
  static Expected<LiveInput> create(const LiveInputOptions& options);
  LiveInput(LiveInput&&) noexcept;
  LiveInput& operator=(LiveInput&&) noexcept;
  ~LiveInput();

  // Problems met loading the profile folders (one line each), for the status line.
  const std::vector<std::string>& profileProblems() const;

  // A device with its descriptor. `fallback` is used when no profile in the folders matches.
  // Attaching a key again replaces the device. Errors: a descriptor that does not parse; a
  // profile that does not fit the device (the device is then attached without it and the
  // Error says so).
  Status attach(const std::string& key, const std::string& name,
                std::span<const uint8_t> descriptor, const DeviceIdentity& identity,
                const Profile* fallback = nullptr);
  // The same with a descriptor parsed already (the DeviceManager's), so it is not read again.
  Status attach(const std::string& key, const std::string& name, ReportDescriptor descriptor,
                const DeviceIdentity& identity, const Profile* fallback = nullptr);
  void detach(const std::string& key);
  bool attached(const std::string& key) const;
  std::vector<std::string> keys() const;

  // One raw report (unknown keys are ignored: the device has gone).
  void report(const std::string& key, std::span<const uint8_t> bytes, uint64_t microseconds);
  // A synthetic movement: `control` of device `key` reports the raw field value `raw` (a
  // relative control: its delta; a button 0/1; an axis its logical value), in a report made
  // from the device's last one. Errors name the device, the control or the value.
  Status inject(const std::string& key, const std::string& control, int32_t raw);

  LiveFrame update(const LiveState& state, double seconds);

  // next_bank, previous_bank, bank:<n> on every device with banks (keyboard shortcuts).
  void switchBank(const std::string& command);

  void beginLearn(const std::string& target);
  void cancelLearn();
  const std::optional<std::string>& learning() const;

  void startTake();
  bool recording() const;
  std::unique_ptr<SceneTake> finishTake(const TakeOptions& options = {});

  std::vector<LiveDeviceView> devices() const;
  // The absolute knobs bound to `target` now, over every device.
  std::vector<Mapper::KnobState> knobsFor(const std::string& target) const;

  struct Device;

 private:
  LiveInput() = default;
  std::optional<LearnResult> detect(Device& d, const LiveState& state, LiveFrame& out);
  Expected<LearnResult> learn(Device& d, size_t control, const LiveState& state);

  LiveInputOptions options_;
  ProfileSet profiles_;
  std::vector<std::unique_ptr<Device>> devices_;
  std::optional<std::string> learning_;
  bool recording_ = false;
  std::set<std::string> touched_;
  std::map<std::string, double> takeValues_;
  TakeRecorder recorder_;
  uint64_t clockUs_ = 0;
};

}  // namespace mimic::hid
