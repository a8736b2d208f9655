#pragma once
// recordDevice: `mimic hid record`'s work. Finds one device (by VID:PID or by path) through a
// HidBackend, reads its report descriptor, opens it with a DeviceManager (the same I/O thread,
// queue and removal handling as the viewer) and collects its input reports until `seconds`
// have passed on the clock, `stop()` says so, or the device goes away; then writes them
// atomically as a hid-recorder file (recording.h: `R:` the descriptor, `E:` each report with
// its time since the first one). A device unplugged mid-recording still gives the file of what
// was recorded.
//
// Errors (Error{message}) name the device or the file: a selector that is neither VID:PID in
// hex nor a /dev path (parseDeviceSelector, a usage error), no such device, a device that
// cannot be opened (a permission error names data/udev/70-mimic.rules), an unreadable
// descriptor, an output file that cannot be written (nothing is left behind).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "mimic/hid/hid_backend.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

struct DeviceSelector {
  std::optional<std::string> path;   // "/dev/hidraw3"
  uint16_t vendor = 0, product = 0;  // when no path: the first device with this pair
  bool matches(const DeviceInfo& info) const;
};
// "0b33:0020" or "/dev/hidrawN"; an Error saying what is expected otherwise.
Expected<DeviceSelector> parseDeviceSelector(const std::string& text);

struct RecordOptions {
  DeviceSelector device;
  std::filesystem::path out;
  double seconds = 0.0;                            // > 0: stop after this long; 0: no limit
  std::function<bool()> stop;                      // checked once a poll; true ends it
  std::function<void(const std::string&)> report;  // progress and the manager's messages
  double pollSeconds = 1.0 / 60.0;                 // real time between polls, > 0
  std::shared_ptr<HidBackend> backend;             // null: hidapiBackend()
  std::function<std::chrono::steady_clock::time_point()> clock;  // null: steady_clock::now
  Status validate() const;
};

struct RecordSummary {
  std::string path;  // the device's
  std::string name;  // as written in the file's N: line
  size_t events = 0;
  bool removed = false;  // the device went away before the end
};

Expected<RecordSummary> recordDevice(const RecordOptions& options);

}  // namespace mimic::hid
