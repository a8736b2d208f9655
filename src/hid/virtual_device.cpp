#include "mimic/hid/virtual_device.h"

#include <algorithm>
#include <cassert>

namespace mimic {
extern const char* const kEmbeddedVirtualDialBoxProfile;
}

namespace mimic::hid {

void insertBits(std::span<uint8_t> data, uint32_t bitOffset, uint32_t bits, int32_t value) {
  assert(bits <= 32 && (bitOffset + bits + 7) / 8 <= data.size());
  const uint32_t v = uint32_t(value);
  for (uint32_t i = 0; i < bits; ++i) {
    const uint32_t bit = bitOffset + i;
    const uint8_t mask = uint8_t(1u << (bit % 8));
    if ((v >> i) & 1u)
      data[bit / 8] |= mask;
    else
      data[bit / 8] &= uint8_t(~mask);
  }
}

Expected<std::vector<uint8_t>> blankInputReport(const ReportDescriptor& descriptor,
                                                uint8_t reportId) {
  const Report* r = descriptor.findReport(ReportKind::Input, reportId);
  if (!r) return Error{"the descriptor has no input report " + std::to_string(reportId)};
  std::vector<uint8_t> bytes(r->bytes(descriptor.usesReportIds), 0);
  if (descriptor.usesReportIds) bytes[0] = reportId;
  return bytes;
}

Status setFieldValue(const ReportDescriptor& descriptor, size_t field, uint32_t element,
                     int32_t value, std::vector<uint8_t>& report) {
  if (field >= descriptor.fields.size()) return Error{"no field " + std::to_string(field)};
  const Field& f = descriptor.fields[field];
  if (f.kind != ReportKind::Input || !f.isVariable() || f.isConstant())
    return Error{"field " + std::to_string(field) + " is not a variable input field"};
  if (element >= f.reportCount)
    return Error{"field " + std::to_string(field) + " has " + std::to_string(f.reportCount) +
                 " elements, not " + std::to_string(element + 1)};
  if (f.reportSize > 32) return Error{"field " + std::to_string(field) + " is wider than 32 bits"};
  if (value < f.logicalMin || value > f.logicalMax)
    return Error{"value " + std::to_string(value) + " is outside the field's logical range [" +
                 std::to_string(f.logicalMin) + ", " + std::to_string(f.logicalMax) + "]"};
  const size_t offset = descriptor.usesReportIds ? 1 : 0;
  const uint32_t bit = f.bitOffset + element * f.reportSize;
  if (report.size() < offset + (bit + f.reportSize + 7) / 8)
    return Error{"the report is too short for field " + std::to_string(field)};
  insertBits(std::span<uint8_t>(report).subspan(offset), bit, f.reportSize, value);
  return {};
}

const std::vector<uint8_t>& VirtualDialBox::descriptorBytes() {
  static const std::vector<uint8_t> bytes = {
      0x05, 0x01,           // Usage Page (Generic Desktop)
      0x09, 0x08,           // Usage (Multi-axis Controller)
      0xa1, 0x01,           // Collection (Application)
      0x09, 0x37,           //   Usage (Dial)
      0x15, 0x81,           //   Logical Minimum (-127)
      0x25, 0x7f,           //   Logical Maximum (127)
      0x75, 0x08,           //   Report Size (8)
      0x95, kVirtualKnobs,  //   Report Count (8)
      0x81, 0x06,           //   Input (Data,Var,Rel): the knobs
      0x09, 0x36,           //   Usage (Slider)
      0x15, 0x00,           //   Logical Minimum (0)
      0x26, 0xff,
      0x00,                   //   Logical Maximum (255)
      0x95, kVirtualFaders,   //   Report Count (4)
      0x81, 0x02,             //   Input (Data,Var,Abs): the faders
      0x05, 0x09,             //   Usage Page (Button)
      0x19, 0x01,             //   Usage Minimum (1)
      0x29, kVirtualButtons,  //   Usage Maximum (8)
      0x15, 0x00,             //   Logical Minimum (0)
      0x25, 0x01,             //   Logical Maximum (1)
      0x75, 0x01,             //   Report Size (1)
      0x95, kVirtualButtons,  //   Report Count (8)
      0x81, 0x02,             //   Input (Data,Var,Abs): the buttons
      0xc0,                   // End Collection
  };
  return bytes;
}

DeviceIdentity VirtualDialBox::identity() {
  DeviceIdentity id;
  id.vendor = 0x0000;
  id.product = 0x6d69;
  id.usagePage = usage_page::kGenericDesktop;
  id.usage = 0x08;
  return id;
}

Expected<Profile> VirtualDialBox::builtInProfile() {
  return parseProfile(kEmbeddedVirtualDialBoxProfile, "built-in mimic_virtual_dial_box.json");
}

VirtualDialBox::VirtualDialBox() = default;

void VirtualDialBox::turn(int knob, int detents) {
  assert(knob >= 0 && knob < kVirtualKnobs);
  if (detents == 0) return;
  pending_[size_t(knob)] += detents;
  dirty_ = true;
}

void VirtualDialBox::setFader(int fader, int position) {
  assert(fader >= 0 && fader < kVirtualFaders);
  position = std::clamp(position, 0, 255);
  if (faders_[size_t(fader)] == position) return;
  faders_[size_t(fader)] = position;
  dirty_ = true;
}

void VirtualDialBox::setButton(int button, bool down) {
  assert(button >= 0 && button < kVirtualButtons);
  const uint8_t bit = uint8_t(1u << button);
  const uint8_t next = down ? uint8_t(buttons_ | bit) : uint8_t(buttons_ & ~bit);
  if (next == buttons_) return;
  // Pending knob and fader movement goes out with the old button state first.
  if (dirty_) emit();
  buttons_ = next;
  dirty_ = true;
  emit();
}

void VirtualDialBox::click(int button) {
  setButton(button, true);
  setButton(button, false);
}

void VirtualDialBox::emit() {
  // Report: 8 signed knob bytes, 4 fader bytes, 1 button byte (the descriptor above).
  // Turns beyond one report's -127..127 go out in several reports.
  do {
    std::vector<uint8_t> r(kVirtualKnobs + kVirtualFaders + 1, 0);
    bool more = false;
    for (int k = 0; k < kVirtualKnobs; ++k) {
      const int step = std::clamp(pending_[size_t(k)], -127, 127);
      pending_[size_t(k)] -= step;
      more = more || pending_[size_t(k)] != 0;
      r[size_t(k)] = uint8_t(int8_t(step));
    }
    for (int f = 0; f < kVirtualFaders; ++f)
      r[size_t(kVirtualKnobs + f)] = uint8_t(faders_[size_t(f)]);
    r.back() = buttons_;
    out_.push_back(std::move(r));
    if (!more) break;
  } while (true);
  dirty_ = false;
}

std::vector<std::vector<uint8_t>> VirtualDialBox::takeReports() {
  if (dirty_) emit();
  std::vector<std::vector<uint8_t>> out;
  out.swap(out_);
  return out;
}

}  // namespace mimic::hid
