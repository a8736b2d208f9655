#pragma once
// HidBackend: the operating-system calls the DeviceManager makes, and nothing else. The one
// implementation in Mimic is hidapiBackend() (hidapi's hidraw backend for enumeration, opens
// and reads, the sysfs report descriptor, libusb for hotplug); everything the manager does
// around those calls (an I/O thread per device, the queue, coalescing, removal, dedupe,
// retries with backoff, the advice for a permission error) lives in device_manager.cpp, so
// tests can drive it with a backend that plays the kernel's part (tests/hid_device_manager_test).
//
// Threads: enumerate(), probe(), reportDescriptor(), open() and watch() are called from the
// thread that calls DeviceManager::poll(); each HidHandle's read() from that device's I/O
// thread only, and its destructor (which closes the device) from the poll() thread after the
// I/O thread has been joined. A watch's callback may run on any thread.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mimic/hid/mapping.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

struct DeviceInfo {
  DeviceIdentity identity;
  std::string path;  // /dev/hidrawN
  std::string manufacturer;
  std::string product;
  uint16_t release = 0;
  uint16_t bus = 0;
  bool canOpen = false;
  std::string whyNot;  // when !canOpen: the error and what to do about it
};

// One open device node; destroying it closes the node (hid_close).
class HidHandle {
 public:
  virtual ~HidHandle() = default;
  // Waits up to timeoutMs for one input report: its length (at most buffer.size()), 0 when
  // none came, or -1 when the device failed (it was unplugged: ENODEV) and will give no more.
  virtual int read(std::span<uint8_t> buffer, int timeoutMs) = 0;
};

// Watching for arrivals and removals; destroying it stops the watch (and joins any thread
// the watch started).
class HotplugWatch {
 public:
  virtual ~HotplugWatch() = default;
};

struct HidOpenResult {
  std::unique_ptr<HidHandle> handle;  // null when the open failed
  int error = 0;                      // errno of the failure; 0 when the OS gave none
};

class HidBackend {
 public:
  virtual ~HidBackend() = default;
  // Every HID device node present now (canOpen / whyNot left unset).
  virtual std::vector<DeviceInfo> enumerate() = 0;
  // Opens the node the way open() will (read-write) and closes it again: nullopt when that
  // works, else errno (EACCES without the udev rule, EBUSY, ENOENT when it went away).
  virtual std::optional<int> probe(const std::string& path) = 0;
  // The node's report descriptor bytes; an Error naming the path.
  virtual Expected<std::vector<uint8_t>> reportDescriptor(const std::string& path) = 0;
  virtual HidOpenResult open(const std::string& path) = 0;
  // Calls `changed` (from any thread) whenever a device may have arrived or left; null when
  // the platform cannot tell (the manager then rescans periodically).
  virtual std::unique_ptr<HotplugWatch> watch(std::function<void()> changed) = 0;
};

// The hidapi (hidraw) + libusb (hotplug) backend, shared by every user in the process.
// Null when hid_init() fails.
std::shared_ptr<HidBackend> hidapiBackend();

}  // namespace mimic::hid
