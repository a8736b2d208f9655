#pragma once
// Input reports made in software: an encoder for any parsed descriptor (the inverse of
// decodeInputReport, for variable fields), and the virtual dial box, an on-screen device for
// users with no hardware. Both produce the bytes a hidraw node would deliver, so what they
// make goes through the same ControlDecoder, Mapper, learn mode and take recording as a real
// device's reports (live_input.h).
//
// The virtual dial box is a HID device that exists only as a descriptor and a state:
//   Dial .. Dial #8       eight endless knobs (Generic Desktop / Dial, relative, -127..127
//                         detents per report);
//   Slider .. Slider #4   four faders with end stops (Generic Desktop / Slider, 0..255);
//   Button 1 .. Button 8  eight buttons.
// Its identity is vendor 0x0000, product 0x6d69 ("mi"), bus 0, top-level usage Generic
// Desktop / Multi-axis Controller; data/devices/mimic_virtual_dial_box.json is its profile
// (built in, so the box works without the source tree; a user profile of the same identity
// wins, which is where learn mode writes).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mimic/hid/mapping.h"
#include "mimic/hid/report_descriptor.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

// Writes `value` into bits [bitOffset, bitOffset + bits) of `data` (after any report id
// byte), little-endian as HID packs them, two's complement for negative values; bits <= 32.
// Precondition: the range lies inside data.
void insertBits(std::span<uint8_t> data, uint32_t bitOffset, uint32_t bits, int32_t value);

// A zeroed input report `reportId` as hidraw delivers it (id byte first when the descriptor
// uses ids); an Error when the descriptor has no such input report.
Expected<std::vector<uint8_t>> blankInputReport(const ReportDescriptor& descriptor,
                                                uint8_t reportId);
// Sets element `element` of variable field `field` in `report` (made by blankInputReport for
// the field's report). Errors: not a variable input field, an element past its count, a value
// outside its logical range.
Status setFieldValue(const ReportDescriptor& descriptor, size_t field, uint32_t element,
                     int32_t value, std::vector<uint8_t>& report);

inline constexpr int kVirtualKnobs = 8;
inline constexpr int kVirtualFaders = 4;
inline constexpr int kVirtualButtons = 8;

class VirtualDialBox {
 public:
  VirtualDialBox();
  static const std::vector<uint8_t>& descriptorBytes();
  static DeviceIdentity identity();
  static const char* name() { return "Mimic virtual dial box"; }
  static const char* key() { return "virtual"; }
  // The built-in profile (data/devices/mimic_virtual_dial_box.json).
  static Expected<Profile> builtInProfile();

  // Knob i (0-based) turned by `detents` (positive: clockwise). Several turns before the next
  // takeReports() add up.
  void turn(int knob, int detents);
  // Fader i moved to `position` in [0, 255] (clamped).
  void setFader(int fader, int position);
  int fader(int i) const { return faders_[size_t(i)]; }
  // Button i (0-based) pressed and released: two reports, so the press is never lost.
  void click(int button);
  void setButton(int button, bool down);

  // The reports the state changes since the last call produce, in order.
  std::vector<std::vector<uint8_t>> takeReports();

 private:
  void emit();
  std::array<int, kVirtualKnobs> pending_{};
  std::array<int, kVirtualFaders> faders_{};
  uint8_t buttons_ = 0;
  bool dirty_ = false;
  std::vector<std::vector<uint8_t>> out_;
};

}  // namespace mimic::hid
