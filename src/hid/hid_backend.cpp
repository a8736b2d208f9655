// The production HidBackend: hidapi's hidraw backend (enumerate, open, read, close), the sysfs
// report descriptor (hidapi 0.13 has no hid_get_report_descriptor) and libusb hotplug. The
// only file in Mimic that includes hidapi or libusb.
#include "mimic/hid/hid_backend.h"

#include <fcntl.h>
#include <hidapi.h>
#include <libusb.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <thread>

#include "mimic/hid/device_manager.h"

namespace mimic::hid {
namespace {

std::string narrow(const wchar_t* w) {
  if (!w) return "";
  std::string s;
  for (; *w; ++w) s += (*w >= 32 && *w < 127) ? char(*w) : '?';
  return s;
}

DeviceInfo infoFrom(const hid_device_info* d) {
  DeviceInfo info;
  info.path = d->path ? d->path : "";
  info.identity.vendor = d->vendor_id;
  info.identity.product = d->product_id;
  info.identity.serial = narrow(d->serial_number);
  info.identity.interfaceNumber = d->interface_number;
  info.identity.usagePage = d->usage_page;
  info.identity.usage = d->usage;
  info.manufacturer = narrow(d->manufacturer_string);
  info.product = narrow(d->product_string);
  info.release = d->release_number;
  return info;
}

// open(2) the node as hidapi will (read-write) to learn why it fails, since hidapi 0.13
// reports no errno for a failed hid_open_path.
std::optional<int> probeOpen(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return errno;
  ::close(fd);
  return std::nullopt;
}

class HidapiHandle final : public HidHandle {
 public:
  explicit HidapiHandle(hid_device* d) : d_(d) {}
  ~HidapiHandle() override { hid_close(d_); }
  int read(std::span<uint8_t> buffer, int timeoutMs) override {
    return hid_read_timeout(d_, buffer.data(), buffer.size(), timeoutMs);
  }

 private:
  hid_device* d_;
};

// libusb's hotplug callbacks, served by a thread of its own.
class LibusbWatch final : public HotplugWatch {
 public:
  static std::unique_ptr<HotplugWatch> start(std::function<void()> changed) {
    std::unique_ptr<LibusbWatch> w(new LibusbWatch(std::move(changed)));
    if (libusb_init(&w->usb_) != 0) {
      w->usb_ = nullptr;
      return nullptr;
    }
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) return nullptr;
    const int rc = libusb_hotplug_register_callback(
        w->usb_,
        libusb_hotplug_event(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                             LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        libusb_hotplug_flag(0), LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        LIBUSB_HOTPLUG_MATCH_ANY, &LibusbWatch::onHotplug, w.get(), &w->callback_);
    if (rc != LIBUSB_SUCCESS) return nullptr;
    w->registered_ = true;
    LibusbWatch* self = w.get();
    w->thread_ = std::thread([self] {
      while (!self->stop_) {
        timeval tv{0, 200000};
        libusb_handle_events_timeout_completed(self->usb_, &tv, nullptr);
      }
    });
    return w;
  }
  ~LibusbWatch() override {
    stop_ = true;
    if (registered_) libusb_hotplug_deregister_callback(usb_, callback_);  // wakes the thread
    if (thread_.joinable()) thread_.join();
    if (usb_) libusb_exit(usb_);
  }

 private:
  explicit LibusbWatch(std::function<void()> changed) : changed_(std::move(changed)) {}
  static int LIBUSB_CALL onHotplug(libusb_context*, libusb_device*, libusb_hotplug_event,
                                   void* self) {
    static_cast<LibusbWatch*>(self)->changed_();
    return 0;  // stay registered
  }

  std::function<void()> changed_;
  libusb_context* usb_ = nullptr;
  libusb_hotplug_callback_handle callback_ = 0;
  bool registered_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class HidapiBackend final : public HidBackend {
 public:
  ~HidapiBackend() override { hid_exit(); }
  std::vector<DeviceInfo> enumerate() override {
    std::vector<DeviceInfo> out;
    hid_device_info* list = hid_enumerate(0, 0);
    for (hid_device_info* d = list; d; d = d->next) out.push_back(infoFrom(d));
    hid_free_enumeration(list);
    return out;
  }
  std::optional<int> probe(const std::string& path) override { return probeOpen(path); }
  Expected<std::vector<uint8_t>> reportDescriptor(const std::string& path) override {
    return readReportDescriptor(path);
  }
  HidOpenResult open(const std::string& path) override {
    if (std::optional<int> err = probeOpen(path)) return {nullptr, *err};
    hid_device* d = hid_open_path(path.c_str());
    if (!d) return {nullptr, 0};
    return {std::make_unique<HidapiHandle>(d), 0};
  }
  std::unique_ptr<HotplugWatch> watch(std::function<void()> changed) override {
    return LibusbWatch::start(std::move(changed));
  }
};

}  // namespace

std::shared_ptr<HidBackend> hidapiBackend() {
  // One per process: hid_init / hid_exit are process-wide.
  static const std::shared_ptr<HidBackend> backend =
      hid_init() == 0 ? std::make_shared<HidapiBackend>() : nullptr;
  return backend;
}

}  // namespace mimic::hid
