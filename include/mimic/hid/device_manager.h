#pragma once
// DeviceManager: the live HID devices (hidapi's hidraw backend), for the viewer's UI loop and
// for `mimic hid list` / `mimic hid record`. The only part of Mimic that does USB I/O.
//
// Enumeration lists every hidraw device with its identity (vendor, product, serial,
// interface, top-level usage page and usage) and whether it can be opened: the node is opened
// read-write the way hidapi will, so a permission error is reported as such, with the udev
// rule to install (data/udev/70-mimic.rules, docs/devices.md). The report descriptor comes
// from sysfs (/sys/class/hidraw/hidrawN/device/report_descriptor), since hidapi 0.13 has no
// hid_get_report_descriptor.
//
// The manager (create()) scans at start and again whenever libusb reports a USB arrival or
// removal (LIBUSB_CAP_HAS_HOTPLUG; a libusb thread handles its events) or, without hotplug,
// every `rescanSeconds`. A device is known by its hidraw path and identity, so the double
// arrival a composite device or a quick replug produces opens it once. An open that fails
// with a permission or busy error is retried with exponential backoff (udev often applies
// the uaccess ACL a moment after the node appears). Each open device has one I/O thread
// reading with hid_read_timeout into a lock-free single-producer single-consumer queue;
// when a read fails (the device was unplugged) the thread stops, and the next poll() closes
// the device, reports its removal and goes on.
//
// poll() is called once per UI frame on the UI thread: it drains the queues, feeds each
// device's DeviceSession (its profile chosen by identity from the profile folders; a device
// with no profile is decoded but maps nothing, which is what learn mode needs) and returns
// the frame's coalesced control events and mapped output per device, plus messages.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mimic/hid/mapping.h"
#include "mimic/hid/session.h"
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

// "/dev/hidraw3" -> "/sys/class/hidraw/hidraw3/device/report_descriptor"; an Error for a
// path that is not a hidraw node.
Expected<std::filesystem::path> sysfsDescriptorPath(const std::string& hidrawPath);
Expected<std::vector<uint8_t>> readReportDescriptor(const std::string& hidrawPath);

// What open(2) of a hidraw node failing with `err` means for the user (EACCES names the
// udev rule). Exposed for tests.
std::string openErrorAdvice(int err, const std::string& path);

// Every hidraw device; `probe` tries to open each to fill canOpen / whyNot.
std::vector<DeviceInfo> enumerateDevices(bool probe);

// A stable key for one device: "0b33:0020:<serial or path>:<interface>".
std::string deviceKey(const DeviceIdentity& id, const std::string& path);

struct DeviceFrame {
  std::string key;
  std::string name;
  std::vector<ControlEvent> events;                // this frame's, coalesced
  MapperOutput output;                             // empty when the device has no profile
  const std::vector<Control>* controls = nullptr;  // valid until the next poll()
};

struct ManagerFrame {
  std::vector<DeviceFrame> devices;
  std::vector<std::string> messages;  // arrivals, removals, open errors (one line each)
};

class DeviceManager {
 public:
  struct Options {
    std::vector<std::filesystem::path> profileFolders;  // searched in order
    int readTimeoutMs = 50;
    double retryInitialSeconds = 0.25;
    double retryMaxSeconds = 8.0;
    double rescanSeconds = 2.0;  // without hotplug
    size_t queueCapacity = 1024;
    bool useHotplug = true;
    // Only devices this accepts are opened (all when empty), e.g. one identity for `record`.
    std::function<bool(const DeviceInfo&)> filter;
  };

  static Expected<std::unique_ptr<DeviceManager>> create(const Options& options);
  ~DeviceManager();
  DeviceManager(const DeviceManager&) = delete;
  DeviceManager& operator=(const DeviceManager&) = delete;

  ManagerFrame poll(double frameSeconds);
  // Raw reports of the last poll() per device key, with their times (for `mimic hid record`).
  struct RawReport {
    std::string key;
    uint64_t microseconds = 0;
    std::vector<uint8_t> bytes;
  };
  const std::vector<RawReport>& lastRawReports() const;
  bool hotplugActive() const;
  std::vector<DeviceInfo> openDevices() const;
  Mapper* mapperFor(const std::string& key);

  struct Impl;

 private:
  explicit DeviceManager(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::hid
