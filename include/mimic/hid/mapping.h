#pragma once
// Mapping profiles and the Mapper: what turning a knob does to the face.
//
// A profile (JSON, format "mimic-hid-profile", version 1; docs/devices.md) is matched to a
// device by identity, never by enumeration order: vendor and product, and optionally serial
// number, interface number and the top-level usage page / usage. Its bindings each tie a
// control (by the name ControlDecoder gives it, "Dial", "Button 5") to a target:
//   "action:<id>", "age", "emphasis:<wrinkle id>"   a scene channel (scene.h ChannelTarget);
//   "playhead"                                      the current frame;
//   "command:<name>"  play_pause, key_pose, record, preset:<preset id>, next_bank,
//                     previous_bank, bank:<n>, learn_mode: fired when a button goes down (or an
//                     encoder moves, once per report).
// with mode "relative" (value += gain * curve(detents); an absolute control in relative
// mode is a rate: value += gain * deflection per second, for spring-return rings and
// sticks) or "absolute" (value = range mapped from the control's travel), gain, an
// acceleration exponent (curve(d) = sign(d) |d|^acceleration, >= 1), range [lo, hi] that
// clamps every target, invert, dead_zone (fraction of the travel around the rest position,
// the centre of a centred control, mapped to rest) and soft_takeover (an absolute knob takes
// over only once it reaches the target's current value, so moving it after a bank switch or
// a UI edit does not make the value jump) and optional (a generic profile's binding that is
// skipped when the device has no such control). "bindings" are always active; "banks" are layers
// of which one is active at a time.
//
// parseProfile() validates everything and reports every problem as "<file>: <JSON pointer>:
// <problem>" ("xpress.json: /banks/0/bindings/2/gain: must be a number"). Mapper::create()
// checks the bindings against the device's controls (an unknown control name, or absolute
// mode on a relative encoder, is an error naming the binding's JSON path).

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mimic/hid/controls.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

struct DeviceIdentity {
  uint16_t vendor = 0;
  uint16_t product = 0;
  std::string serial;        // empty: unknown
  int interfaceNumber = -1;  // -1: unknown
  uint16_t usagePage = 0;    // top-level collection; 0: unknown
  uint16_t usage = 0;
};

// Vendor and product, or a top-level usage alone for a generic profile ("any gamepad").
struct ProfileMatch {
  std::optional<uint16_t> vendor;
  std::optional<uint16_t> product;
  std::optional<std::string> serial;
  std::optional<int> interfaceNumber;
  std::optional<uint16_t> usagePage;
  std::optional<uint16_t> usage;
  bool matches(const DeviceIdentity& id) const;
  // How specific the match is (more fields given, higher), to pick the best of several.
  int specificity() const;
};

enum class BindingMode { Relative, Absolute };

struct Binding {
  std::string control;
  std::string target;  // "action:<id>", "age", "emphasis:<id>", "playhead", "command:<name>"
  BindingMode mode = BindingMode::Relative;
  double gain = 0.01;
  double acceleration = 1.0;
  double rangeMin = 0.0;
  double rangeMax = 1.0;
  bool invert = false;
  double deadZone = 0.0;
  bool softTakeover = true;
  bool optional = false;  // a generic profile's binding: skipped when the device lacks the control
  std::string path;       // JSON pointer of the binding in its file, for messages

  bool isCommand() const { return target.rfind("command:", 0) == 0; }
  std::string command() const { return isCommand() ? target.substr(8) : ""; }
};

struct Bank {
  std::string name;
  std::vector<Binding> bindings;
};

struct Profile {
  std::string name;
  std::string source;  // the file it came from
  ProfileMatch match;
  std::vector<Binding> bindings;
  std::vector<Bank> banks;
};

Expected<Profile> parseProfile(const std::string& text, const std::string& sourceName);
Expected<Profile> loadProfile(const std::filesystem::path& path);

// Every *.json profile in the folders, in order (data/devices/, then the user's folder); a
// later folder's profile wins over an earlier one of equal specificity. Unreadable or invalid
// files are reported in `problems` and skipped.
struct ProfileSet {
  std::vector<Profile> profiles;
  std::vector<std::string> problems;
  const Profile* bestFor(const DeviceIdentity& id) const;
};
ProfileSet loadProfiles(const std::vector<std::filesystem::path>& folders);
// $XDG_CONFIG_HOME/mimic/devices or ~/.config/mimic/devices.
std::filesystem::path userProfileFolder();

struct ParameterChange {
  std::string target;  // a scene channel target or "playhead"
  double value = 0.0;
};

struct MapperOutput {
  std::vector<ParameterChange> changes;
  std::vector<std::string> commands;  // command names, in order
};

class Mapper {
 public:
  static Expected<Mapper> create(const Profile& profile, const std::vector<Control>& controls);
  Mapper(Mapper&&) = default;
  Mapper& operator=(Mapper&&) = default;
  Mapper(const Mapper&) = delete;  // layers_ point into profile_

  // The value a target has now (from the scene at the playhead, or a UI edit): relative
  // bindings start from it, and soft takeover waits for absolute knobs to reach it.
  void setValue(const std::string& target, double value);
  std::optional<double> value(const std::string& target) const;

  // One UI frame: the frame's (coalesced) events, and its length in seconds for rate
  // bindings. Bank commands are applied here; other commands are returned.
  MapperOutput update(const std::vector<ControlEvent>& events, double seconds);

  size_t bank() const { return bank_; }
  size_t bankCount() const { return profile_.banks.size(); }
  void setBank(size_t bank);
  const Profile& profile() const { return profile_; }

  // The absolute bindings of the active layers whose knob has reported a position: where the
  // knob points, in the target's units, and whether it has taken over its target yet (soft
  // takeover), for the viewer to show the knob beside the value it waits for.
  struct KnobState {
    std::string control, target;
    double knob = 0.0;
    bool engaged = false;
  };
  std::vector<KnobState> knobStates() const;

 private:
  struct Bound {
    const Binding* binding;
    int control;
  };
  std::vector<Bound> active(int control) const;
  void apply(const Binding& b, const Control& c, const ControlEvent& e, MapperOutput& out);
  void disengageAbsolute();

  Mapper() = default;

  Profile profile_;
  std::vector<Control> controls_;
  std::vector<std::vector<Bound>> layers_;  // [0]: always active; [1 + i]: bank i
  size_t bank_ = 0;
  std::map<std::string, double> values_;
  std::map<const Binding*, double> lastTarget_;  // soft takeover: the knob's previous target
  std::map<const Binding*, bool> engaged_;
  std::map<const Binding*, double> knob_;  // absolute bindings: the knob's last target value
  std::map<int, double> deflection_;       // rate bindings: the control's current deflection
};

}  // namespace mimic::hid
