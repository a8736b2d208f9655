// The HID transport: hidapi (hidraw backend) for enumeration and reads, libusb for hotplug.
#include "mimic/hid/device_manager.h"

#include <fcntl.h>
#include <hidapi.h>
#include <libusb.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "mimic/hid/spsc_queue.h"
#include "mimic/util/atomic_file.h"

namespace mimic::hid {
namespace {

using Clock = std::chrono::steady_clock;

std::string narrow(const wchar_t* w) {
  if (!w) return "";
  std::string s;
  for (; *w; ++w) s += (*w >= 32 && *w < 127) ? char(*w) : '?';
  return s;
}

struct QueuedReport {
  uint64_t microseconds = 0;
  std::vector<uint8_t> bytes;
};

// The top-level usage of a node, from its descriptor (hidapi 0.13's hidraw backend reports
// it too, but only for the first collection).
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

bool retryable(int err) {
  return err == EACCES || err == EPERM || err == EBUSY || err == ENOENT;
}

}  // namespace

Expected<std::filesystem::path> sysfsDescriptorPath(const std::string& hidrawPath) {
  const std::string name = std::filesystem::path(hidrawPath).filename().string();
  if (name.rfind("hidraw", 0) != 0 || name.size() == 6 ||
      name.find_first_not_of("0123456789", 6) != std::string::npos)
    return Error{hidrawPath + ": not a hidraw device node (/dev/hidrawN)"};
  return std::filesystem::path("/sys/class/hidraw") / name / "device" / "report_descriptor";
}

Expected<std::vector<uint8_t>> readReportDescriptor(const std::string& hidrawPath) {
  Expected<std::filesystem::path> p = sysfsDescriptorPath(hidrawPath);
  if (!p) return p.error();
  Expected<std::string> bytes = readFile(*p);
  if (!bytes) return Error{hidrawPath + ": report descriptor: " + bytes.error().message};
  return std::vector<uint8_t>(bytes->begin(), bytes->end());
}

std::string openErrorAdvice(int err, const std::string& path) {
  std::string m = path + ": " + std::strerror(err);
  if (err == EACCES || err == EPERM)
    m += "; install the udev rule: sudo cp data/udev/70-mimic.rules /etc/udev/rules.d/ && sudo "
         "udevadm control --reload-rules && sudo udevadm trigger, then replug (docs/devices.md)";
  else if (err == EBUSY)
    m += "; another program holds the device";
  return m;
}

std::vector<DeviceInfo> enumerateDevices(bool probe) {
  std::vector<DeviceInfo> out;
  if (hid_init() != 0) return out;
  hid_device_info* list = hid_enumerate(0, 0);
  for (hid_device_info* d = list; d; d = d->next) {
    DeviceInfo info = infoFrom(d);
    if (probe) {
      if (std::optional<int> err = probeOpen(info.path))
        info.whyNot = openErrorAdvice(*err, info.path);
      else
        info.canOpen = true;
    }
    out.push_back(std::move(info));
  }
  hid_free_enumeration(list);
  return out;
}

std::string deviceKey(const DeviceIdentity& id, const std::string& path) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04x:%04x:", id.vendor, id.product);
  return buf + (id.serial.empty() ? path : id.serial) + ":" + std::to_string(id.interfaceNumber);
}

struct OpenDevice {
  DeviceInfo info;
  std::string key;
  hid_device* handle = nullptr;
  std::thread reader;
  std::atomic<bool> stop{false};
  std::atomic<bool> failed{false};
  std::atomic<uint64_t> dropped{0};
  SpscQueue<QueuedReport> queue;
  std::optional<DeviceSession> session;
  Clock::time_point start = Clock::now();
  explicit OpenDevice(size_t capacity) : queue(capacity) {}
};

struct Retry {
  DeviceInfo info;
  double delay = 0.0;
  Clock::time_point next;
};

struct DeviceManager::Impl {
  Options options;
  ProfileSet profiles;
  std::vector<std::unique_ptr<OpenDevice>> open;
  std::map<std::string, Retry> retry;  // by key
  std::set<std::string> rejected;      // bad descriptors: not retried while present
  std::vector<RawReport> raw;
  libusb_context* usb = nullptr;
  libusb_hotplug_callback_handle hotplug = 0;
  bool hotplugActive = false;
  std::thread usbThread;
  std::atomic<bool> usbStop{false};
  std::atomic<bool> rescan{true};
  std::optional<Clock::time_point> followUp;
  Clock::time_point lastScan = Clock::now();
  std::vector<std::string> messages;

  ~Impl() {
    if (hotplugActive) {
      usbStop = true;
      libusb_hotplug_deregister_callback(usb, hotplug);  // wakes the event thread
      if (usbThread.joinable()) usbThread.join();
    }
    if (usb) libusb_exit(usb);
    for (auto& d : open) close(*d);
    hid_exit();
  }

  static int LIBUSB_CALL onHotplug(libusb_context*, libusb_device*, libusb_hotplug_event,
                                   void* self) {
    static_cast<Impl*>(self)->rescan = true;
    return 0;  // stay registered
  }

  void startHotplug() {
    if (!options.useHotplug || libusb_init(&usb) != 0) {
      usb = nullptr;
      return;
    }
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) return;
    const int rc = libusb_hotplug_register_callback(
        usb,
        libusb_hotplug_event(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                             LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        libusb_hotplug_flag(0), LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        LIBUSB_HOTPLUG_MATCH_ANY, &Impl::onHotplug, this, &hotplug);
    if (rc != LIBUSB_SUCCESS) return;
    hotplugActive = true;
    usbThread = std::thread([this] {
      while (!usbStop) {
        timeval tv{0, 200000};
        libusb_handle_events_timeout_completed(usb, &tv, nullptr);
      }
    });
  }

  void close(OpenDevice& d) {
    d.stop = true;
    if (d.reader.joinable()) d.reader.join();
    if (d.handle) hid_close(d.handle);
    d.handle = nullptr;
  }

  bool isOpen(const std::string& key, const std::string& path) const {
    for (const auto& d : open)
      if (d->key == key || d->info.path == path) return true;
    return false;
  }

  void scheduleRetry(const DeviceInfo& info, const std::string& key, const std::string& why) {
    Retry& r = retry[key];
    const bool first = r.delay == 0.0;
    r.info = info;
    r.delay = first ? options.retryInitialSeconds : std::min(r.delay * 2, options.retryMaxSeconds);
    r.next = Clock::now() +
             std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r.delay));
    if (first) messages.push_back(why + " (retrying)");
  }

  void tryOpen(const DeviceInfo& info, const std::string& key) {
    if (std::optional<int> err = probeOpen(info.path)) {
      if (retryable(*err))
        scheduleRetry(info, key, openErrorAdvice(*err, info.path));
      else {
        messages.push_back(openErrorAdvice(*err, info.path));
        rejected.insert(key);
      }
      return;
    }
    Expected<std::vector<uint8_t>> bytes = readReportDescriptor(info.path);
    Expected<ReportDescriptor> desc =
        bytes ? parseReportDescriptor(*bytes) : Expected<ReportDescriptor>(bytes.error());
    if (!desc) {
      messages.push_back(info.path + ": " + desc.error().message + " (device ignored)");
      rejected.insert(key);
      return;
    }
    const Profile* profile = profiles.bestFor(info.identity);
    Expected<DeviceSession> session =
        DeviceSession::create(*desc, info.identity, profile ? *profile : Profile{});
    if (!session) {
      messages.push_back(session.error().message + " (device opened without its profile)");
      session = DeviceSession::create(*desc, info.identity, Profile{});
    }
    hid_device* handle = hid_open_path(info.path.c_str());
    if (!handle) {
      scheduleRetry(info, key, info.path + ": hidapi could not open the device");
      return;
    }
    retry.erase(key);
    auto d = std::make_unique<OpenDevice>(options.queueCapacity);
    d->info = info;
    d->info.canOpen = true;
    d->key = key;
    d->handle = handle;
    d->session.emplace(std::move(session).value());
    OpenDevice* raw = d.get();
    const int timeout = options.readTimeoutMs;
    d->reader = std::thread([raw, timeout] {
      std::vector<uint8_t> buf(kMaxReportBytes + 1);
      while (!raw->stop) {
        const int n = hid_read_timeout(raw->handle, buf.data(), buf.size(), timeout);
        if (n < 0) {  // the device went away (ENODEV) or broke: stop, poll() closes it
          raw->failed = true;
          return;
        }
        if (n == 0) continue;
        const auto us =
            std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - raw->start);
        if (!raw->queue.push({uint64_t(us.count()), {buf.begin(), buf.begin() + n}}))
          ++raw->dropped;
      }
    });
    messages.push_back("opened " + info.path + " (" + info.product + ", " +
                       (profile ? "profile " + profile->name : std::string("no profile")) + ")");
    open.push_back(std::move(d));
  }

  void scan() {
    lastScan = Clock::now();
    std::vector<DeviceInfo> present = enumerateDevices(false);
    std::set<std::string> keys;
    for (const DeviceInfo& info : present) {
      const std::string key = deviceKey(info.identity, info.path);
      keys.insert(key);
      if (options.filter && !options.filter(info)) continue;
      if (isOpen(key, info.path) || rejected.count(key)) continue;  // double arrivals: once
      auto r = retry.find(key);
      if (r != retry.end() && Clock::now() < r->second.next) continue;
      tryOpen(info, key);
    }
    // Forget devices that went away, so they are tried afresh when they come back.
    for (auto it = retry.begin(); it != retry.end();)
      it = keys.count(it->first) ? std::next(it) : retry.erase(it);
    for (auto it = rejected.begin(); it != rejected.end();)
      it = keys.count(*it) ? std::next(it) : rejected.erase(it);
  }

  bool retryDue() const {
    for (const auto& [key, r] : retry)
      if (Clock::now() >= r.next) return true;
    return false;
  }
};

DeviceManager::DeviceManager(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DeviceManager::~DeviceManager() = default;

Expected<std::unique_ptr<DeviceManager>> DeviceManager::create(const Options& options) {
  if (hid_init() != 0) return Error{"hidapi: hid_init failed"};
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->profiles = loadProfiles(options.profileFolders);
  for (const std::string& p : impl->profiles.problems) impl->messages.push_back(p);
  impl->startHotplug();
  return std::unique_ptr<DeviceManager>(new DeviceManager(std::move(impl)));
}

bool DeviceManager::hotplugActive() const {
  return impl_->hotplugActive;
}

ManagerFrame DeviceManager::poll(double frameSeconds) {
  Impl& m = *impl_;
  const auto now = Clock::now();
  const bool periodic =
      !m.hotplugActive && now - m.lastScan > std::chrono::duration<double>(m.options.rescanSeconds);
  if (m.rescan.exchange(false)) {
    m.scan();
    // The hidraw node appears a little after the USB arrival: look again shortly.
    m.followUp = now + std::chrono::milliseconds(500);
  } else if (periodic || m.retryDue() || (m.followUp && now >= *m.followUp)) {
    m.followUp.reset();
    m.scan();
  }
  ManagerFrame frame;
  m.raw.clear();
  for (auto it = m.open.begin(); it != m.open.end();) {
    OpenDevice& d = **it;
    QueuedReport r;
    while (d.queue.pop(r)) {
      d.session->report(r.bytes, r.microseconds);
      m.raw.push_back({d.key, r.microseconds, std::move(r.bytes)});
    }
    DeviceFrame df;
    df.key = d.key;
    df.name = d.info.product;
    df.output = d.session->endFrame(frameSeconds);
    df.events = d.session->frameEvents();
    df.controls = &d.session->decoder().controls();
    if (d.failed) {
      m.close(d);
      m.messages.push_back("removed " + d.info.path + " (" + d.info.product + ")");
      df.controls = nullptr;  // its last events still count; the controls go with it
      frame.devices.push_back(std::move(df));
      it = m.open.erase(it);
      continue;
    }
    frame.devices.push_back(std::move(df));
    ++it;
  }
  frame.messages = std::move(m.messages);
  m.messages.clear();
  return frame;
}

const std::vector<DeviceManager::RawReport>& DeviceManager::lastRawReports() const {
  return impl_->raw;
}

std::vector<DeviceInfo> DeviceManager::openDevices() const {
  std::vector<DeviceInfo> out;
  for (const auto& d : impl_->open) out.push_back(d->info);
  return out;
}

Mapper* DeviceManager::mapperFor(const std::string& key) {
  for (auto& d : impl_->open)
    if (d->key == key) return &d->session->mapper();
  return nullptr;
}

}  // namespace mimic::hid
