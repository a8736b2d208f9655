#pragma once
// hid-recorder text files (the freedesktop hid-tools format, `.hid`): one HID device's name,
// identity, report descriptor and a timed list of the input reports it sent.
//
//   # comment lines (hid-recorder prints the decoded descriptor and events as comments)
//   N: Contour Design ShuttleXpress          device name
//   I: 3 0b33 0020                           bus, vendor and product, hexadecimal
//   P: usb-0000:00:14.0-2/input0             physical path (optional)
//   R: 26 05 0c 09 01 a1 01 ...              descriptor: byte count (decimal), then hex bytes
//   E: 000012.345678 5 00 07 00 00 00        event: seconds.microseconds, byte count, bytes
//   D: 0                                     device index (hid-recorder writes it when it
//                                            records several devices; only device 0 is read)
//
// parseHidRecording() requires exactly one R: line before any E: line, byte counts that match
// the bytes given, hex bytes 00..ff, timestamps that never go back in time, and at most
// kMaxDescriptorBytes / kMaxReportBytes per line; errors name the source and line
// ("knob.hid:7: E: line declares 5 bytes, 4 given"). Unknown line kinds are errors too, so
// a file that is not hid-recorder output is not silently read as an empty recording.
// serializeHidRecording() writes a file that parseHidRecording() reads back equal.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic::hid {

struct HidEvent {
  uint64_t microseconds = 0;   // since the recording started
  std::vector<uint8_t> bytes;  // the report as hidraw delivers it (report id byte first)
  bool operator==(const HidEvent&) const = default;
};

struct HidRecording {
  std::string name;
  uint32_t bus = 0;  // 3: USB, 5: Bluetooth (linux/input.h BUS_*)
  uint16_t vendor = 0;
  uint16_t product = 0;
  std::string phys;
  std::vector<uint8_t> descriptor;
  std::vector<HidEvent> events;
  bool operator==(const HidRecording&) const = default;
};

Expected<HidRecording> parseHidRecording(const std::string& text, const std::string& sourceName);
Expected<HidRecording> loadHidRecording(const std::filesystem::path& path);

// Comments (`#` lines) are not kept; `header` lines, when given, are written as comments.
std::string serializeHidRecording(const HidRecording& recording,
                                  const std::vector<std::string>& header = {});
// One E: line, "E: 000012.345678 5 00 07 00 00 00", for streaming writers.
std::string formatEventLine(const HidEvent& event);

}  // namespace mimic::hid
