#pragma once
// DeviceManager: the live HID devices, for the viewer's UI loop and for `mimic hid list` /
// `mimic hid record`. The OS calls go through a HidBackend (hid_backend.h: hidapi's hidraw
// backend and libusb in production, a scripted kernel in tests); this is the logic around them.
//
// Enumeration lists every hidraw device with its identity (vendor, product, serial,
// interface, top-level usage page and usage) and whether it can be opened: the node is opened
// read-write the way hidapi will, so a permission error is reported as such, with the udev
// rule to install (data/udev/70-mimic.rules, docs/devices.md). The report descriptor comes
// from sysfs (/sys/class/hidraw/hidrawN/device/report_descriptor), since hidapi 0.13 has no
// hid_get_report_descriptor.
//
// The manager (create()) scans at start and again whenever the backend's watch reports an
// arrival or removal (libusb hotplug; again 0.5 s later, since the hidraw node follows the USB
// event) or, without a watch, every `rescanSeconds`. A device is known by its hidraw path and
// identity, so the double arrival a composite device or a quick replug produces opens it once.
// An open that fails with a permission or busy error (EACCES, EPERM, EBUSY) is retried with
// exponential backoff, retryInitialSeconds doubling up to retryMaxSeconds (udev often applies
// the uaccess ACL a moment after the node appears); the first failure is one message, the
// retries are silent. Any other error (ENOENT: the node went away) is one message and no retry
// while the device stays listed. Each open device has one I/O thread reading with a timeout of
// readTimeoutMs into a lock-free single-producer single-consumer queue; reports that do not fit
// are counted and said (DeviceFrame::droppedReports). When a read fails (the device was
// unplugged) the thread stops, and the next poll() delivers what it queued, closes the device,
// reports its removal once and goes on; when it comes back it is opened afresh. Destruction
// stops every I/O thread first and then joins them, so it waits one read timeout, not one per
// device.
//
// poll() is called once per UI frame on the UI thread: it drains the queues, feeds each
// device's DeviceSession (its profile chosen by identity from the profile folders; a device
// with no profile is decoded but maps nothing, which is what learn mode needs) and returns
// the frame's coalesced control events and mapped output per device, plus messages. With
// Options::decode off the manager is the transport only: no session, no profile, no events or
// mapped output, just each frame's raw reports (lastRawReports()) and each device's parsed
// descriptor (descriptorFor()), for a caller that decodes and maps them itself (the viewer's
// LiveInput, which feeds its mappers the document's values), so a report is decoded once.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mimic/hid/hid_backend.h"
#include "mimic/hid/mapping.h"
#include "mimic/hid/session.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

// "/dev/hidraw3" -> "/sys/class/hidraw/hidraw3/device/report_descriptor"; an Error for a
// path that is not a hidraw node.
Expected<std::filesystem::path> sysfsDescriptorPath(const std::string& hidrawPath);
Expected<std::vector<uint8_t>> readReportDescriptor(const std::string& hidrawPath);

// What open(2) of a hidraw node failing with `err` means for the user (EACCES names the
// udev rule). Exposed for tests.
std::string openErrorAdvice(int err, const std::string& path);

// Every device `backend` lists; `probe` tries to open each to fill canOpen / whyNot. The
// overload without a backend uses hidapiBackend() (nothing when hidapi cannot start).
std::vector<DeviceInfo> enumerateDevices(HidBackend& backend, bool probe);
std::vector<DeviceInfo> enumerateDevices(bool probe);

// A stable key for one device: "0b33:0020:<serial or path>:<interface>".
std::string deviceKey(const DeviceIdentity& id, const std::string& path);

struct DeviceFrame {
  std::string key;
  std::string name;
  std::vector<ControlEvent> events;                // this frame's, coalesced
  MapperOutput output;                             // empty when the device has no profile
  const std::vector<Control>* controls = nullptr;  // valid until the next poll(); null undecoded
  // Reports the I/O thread could not queue since the previous poll() (the queue was full:
  // the UI fell behind); also said in ManagerFrame::messages.
  uint64_t droppedReports = 0;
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
    // false: the transport only (see the contract above).
    bool decode = true;
    // Only devices this accepts are opened (all when empty), e.g. one identity for `record`.
    std::function<bool(const DeviceInfo&)> filter;
    // The OS calls (hid_backend.h); null: hidapiBackend(). Tests pass one of their own.
    std::shared_ptr<HidBackend> backend;
    // The time for retries, rescans and report timestamps; null: steady_clock::now. Called
    // from the I/O threads too, so it must be thread-safe.
    std::function<std::chrono::steady_clock::time_point()> clock;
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
  Mapper* mapperFor(const std::string& key);  // null for an unknown key or without decoding
  // The parsed report descriptor of an open device (its controls are DeviceFrame::controls),
  // or null for a key that is not open; valid until the next poll().
  const ReportDescriptor* descriptorFor(const std::string& key) const;

  struct Impl;

 private:
  explicit DeviceManager(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::hid
