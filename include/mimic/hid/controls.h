#pragma once
// Controls: what a HID device's fields mean to an artist. A ControlDecoder turns a parsed
// report descriptor into named controls of three kinds, and input reports into events:
//   Button    a 1-bit field (variable) or a usage of an array field; value 0 or 1;
//   Absolute  an axis, fader or knob with end stops; value normalised to [0, 1] over its
//             logical range (and `centred` when that range straddles 0, like a joystick or
//             a spring-return shuttle ring);
//   Relative  an endless encoder; value is the movement in detents since the last report.
//             A relative field gives its value directly; an absolute counter that wraps (the
//             HID Wrap flag, or a quirk) is turned into deltas modulo its range, the shortest
//             way round. A Resolution Multiplier feature in the control's collection divides
//             the deltas (assumed set to its logical maximum, as the Linux kernel does).
// Names are the usage's short name ("Dial", "Wheel", "Button 5", "X"), with " #2", " #3" for
// later controls of the same usage, so a profile's bindings read like the device.
//
// Quirks fix what a descriptor gets wrong, keyed by vendor and product: the Contour Shuttle
// family declares its jog wheel Relative although it sends an absolute 8-bit counter, and its
// shuttle ring Relative although it sends a position -7..7.
//
// Events are emitted only on change: buttons and absolute controls when the value differs
// from the previous report's, relative ones when they moved. The first report of a wrapping
// counter only sets its reference. coalesce() merges one UI frame's events per control (sums
// relative deltas, keeps the last absolute value, keeps every button transition so a quick
// press inside one frame is not lost).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mimic/hid/report_descriptor.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

enum class ControlKind { Button, Absolute, Relative };
const char* toString(ControlKind kind);

enum class QuirkFix {
  CounterToRelative,   // the field is an absolute counter that wraps: make it an encoder
  RelativeIsAbsolute,  // the field is declared Relative but holds a position
};

struct Quirk {
  uint16_t vendor = 0;
  uint16_t product = 0;
  uint32_t usage = 0;  // extended usage of the field
  QuirkFix fix = QuirkFix::CounterToRelative;
  const char* reason = "";
};
std::span<const Quirk> builtInQuirks();

struct Control {
  std::string name;
  uint32_t usage = 0;
  ControlKind kind = ControlKind::Button;
  int32_t logicalMin = 0;
  int32_t logicalMax = 1;
  bool centred = false;         // absolute with logicalMin < 0 < logicalMax
  bool counter = false;         // relative made from a wrapping absolute counter
  double multiplier = 1.0;      // resolution multiplier: raw units per detent
  const char* quirk = nullptr;  // the quirk's reason when one applied
  size_t field = 0;
  uint8_t reportId = 0;
};

struct ControlEvent {
  size_t control = 0;
  ControlKind kind = ControlKind::Button;
  double value = 0.0;  // button 0/1; absolute [0, 1]; relative detents moved
  int32_t raw = 0;     // the field value as reported
  uint64_t microseconds = 0;
};

class ControlDecoder {
 public:
  static ControlDecoder create(ReportDescriptor descriptor, uint16_t vendor, uint16_t product,
                               std::span<const Quirk> quirks = builtInQuirks());

  const ReportDescriptor& descriptor() const { return descriptor_; }
  const std::vector<Control>& controls() const { return controls_; }
  // Index of the control named `name`, or -1.
  int find(const std::string& name) const;

  // Decodes one input report and appends its events. A report the descriptor does not
  // declare is an Error and changes no state.
  Status feed(std::span<const uint8_t> report, uint64_t microseconds,
              std::vector<ControlEvent>* out);

 private:
  ReportDescriptor descriptor_;
  std::vector<Control> controls_;
  // fieldElement_[field][element] -> control for variable fields; arrayUsage_ for arrays.
  std::vector<std::vector<int>> fieldElement_;
  std::vector<std::vector<std::pair<uint32_t, int>>> arrayUsage_;
  std::vector<int32_t> last_;
  std::vector<bool> seen_;
};

// Merges one frame's events in place (order kept by each control's first event).
void coalesce(std::vector<ControlEvent>& events);

}  // namespace mimic::hid
