// The HID transport's logic: scans, opens with retries, an I/O thread per device, the queues,
// removal. The OS calls are the HidBackend's (hid_backend.cpp in production).
#include "mimic/hid/device_manager.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "mimic/hid/spsc_queue.h"
#include "mimic/util/atomic_file.h"

namespace mimic::hid {
namespace {

using Clock = std::chrono::steady_clock;

struct QueuedReport {
  uint64_t microseconds = 0;
  std::vector<uint8_t> bytes;
};

// Permission and busy errors clear up by themselves (udev applies the ACL late; another
// program lets go); anything else, such as ENOENT for a node that went away, does not.
bool retryable(int err) {
  return err == EACCES || err == EPERM || err == EBUSY;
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
  if (err == 0) return path + ": hidapi could not open the device";
  std::string m = path + ": " + std::strerror(err);
  if (err == EACCES || err == EPERM)
    m += "; install the udev rule: sudo cp data/udev/70-mimic.rules /etc/udev/rules.d/ && sudo "
         "udevadm control --reload-rules && sudo udevadm trigger, then replug (docs/devices.md)";
  else if (err == EBUSY)
    m += "; another program holds the device";
  return m;
}

std::vector<DeviceInfo> enumerateDevices(HidBackend& backend, bool probe) {
  std::vector<DeviceInfo> out = backend.enumerate();
  if (probe)
    for (DeviceInfo& info : out) {
      if (std::optional<int> err = backend.probe(info.path))
        info.whyNot = openErrorAdvice(*err, info.path);
      else
        info.canOpen = true;
    }
  return out;
}

std::vector<DeviceInfo> enumerateDevices(bool probe) {
  const std::shared_ptr<HidBackend> backend = hidapiBackend();
  return backend ? enumerateDevices(*backend, probe) : std::vector<DeviceInfo>{};
}

std::string deviceKey(const DeviceIdentity& id, const std::string& path) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04x:%04x:", id.vendor, id.product);
  return buf + (id.serial.empty() ? path : id.serial) + ":" + std::to_string(id.interfaceNumber);
}

struct OpenDevice {
  DeviceInfo info;
  std::string key;
  std::unique_ptr<HidHandle> handle;
  std::thread reader;
  std::atomic<bool> stop{false};
  std::atomic<bool> failed{false};
  std::atomic<uint64_t> dropped{0};
  uint64_t droppedSaid = 0;
  SpscQueue<QueuedReport> queue;
  ReportDescriptor descriptor;
  std::optional<DeviceSession> session;  // none without Options::decode
  Clock::time_point start;
  explicit OpenDevice(size_t capacity) : queue(capacity) {}
};

struct Retry {
  DeviceInfo info;
  double delay = 0.0;
  Clock::time_point next;
};

struct DeviceManager::Impl {
  Options options;
  std::shared_ptr<HidBackend> backend;
  ProfileSet profiles;
  std::vector<std::unique_ptr<OpenDevice>> open;
  std::map<std::string, Retry> retry;  // by key
  std::set<std::string> rejected;      // bad descriptors, lasting errors: not retried while present
  std::vector<RawReport> raw;
  std::unique_ptr<HotplugWatch> watch;
  std::atomic<bool> rescan{true};
  std::optional<Clock::time_point> followUp;
  Clock::time_point lastScan;
  std::vector<std::string> messages;

  Clock::time_point now() const { return options.clock ? options.clock() : Clock::now(); }

  ~Impl() {
    watch.reset();  // joins the watch's thread before anything it could wake goes
    // Every reader is told first and joined after, so the wait is one read timeout in all.
    for (auto& d : open) d->stop = true;
    for (auto& d : open) close(*d);
  }

  void close(OpenDevice& d) {
    d.stop = true;
    if (d.reader.joinable()) d.reader.join();
    d.handle.reset();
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
    r.next =
        now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r.delay));
    if (first) messages.push_back(why + " (retrying)");
  }

  void startReader(OpenDevice* d) {
    const int timeout = options.readTimeoutMs;
    d->reader = std::thread([this, d, timeout] {
      std::vector<uint8_t> buf(kMaxReportBytes + 1);
      while (!d->stop) {
        const int n = d->handle->read(buf, timeout);
        if (n < 0) {  // the device went away (ENODEV) or broke: stop, poll() closes it
          d->failed = true;
          return;
        }
        if (n == 0) continue;
        const size_t len = std::min(size_t(n), buf.size());
        const auto us = std::chrono::duration_cast<std::chrono::microseconds>(now() - d->start);
        if (!d->queue.push({uint64_t(std::max<int64_t>(0, us.count())),
                            {buf.begin(), buf.begin() + ptrdiff_t(len)}}))
          ++d->dropped;
      }
    });
  }

  void tryOpen(const DeviceInfo& info, const std::string& key) {
    HidOpenResult opened = backend->open(info.path);
    if (!opened.handle) {
      // hidapi failing without an errno is retried too: the node was there a moment ago.
      if (opened.error == 0 || retryable(opened.error)) {
        scheduleRetry(info, key, openErrorAdvice(opened.error, info.path));
      } else {
        messages.push_back(openErrorAdvice(opened.error, info.path));
        rejected.insert(key);
      }
      return;
    }
    Expected<std::vector<uint8_t>> bytes = backend->reportDescriptor(info.path);
    Expected<ReportDescriptor> desc =
        bytes ? parseReportDescriptor(*bytes) : Expected<ReportDescriptor>(bytes.error());
    if (!desc) {
      messages.push_back(info.path + ": " + desc.error().message + " (device ignored)");
      rejected.insert(key);
      return;  // the handle closes here
    }
    retry.erase(key);
    auto d = std::make_unique<OpenDevice>(options.queueCapacity);
    d->info = info;
    d->info.canOpen = true;
    d->key = key;
    d->handle = std::move(opened.handle);
    d->descriptor = *desc;
    std::string how;  // the profile, where this manager decodes
    if (options.decode) {
      const Profile* profile = profiles.bestFor(info.identity);
      Expected<DeviceSession> session =
          DeviceSession::create(*desc, info.identity, profile ? *profile : Profile{});
      if (!session) {
        messages.push_back(session.error().message + " (device opened without its profile)");
        profile = nullptr;
        session = DeviceSession::create(*desc, info.identity, Profile{});
      }
      d->session.emplace(std::move(session).value());
      how = profile ? ", profile " + profile->name : std::string(", no profile");
    }
    d->start = now();
    startReader(d.get());
    messages.push_back("opened " + info.path + " (" + info.product + how + ")");
    open.push_back(std::move(d));
  }

  void scan() {
    lastScan = now();
    std::vector<DeviceInfo> present = backend->enumerate();
    std::set<std::string> keys;
    for (const DeviceInfo& info : present) {
      const std::string key = deviceKey(info.identity, info.path);
      keys.insert(key);
      if (options.filter && !options.filter(info)) continue;
      if (isOpen(key, info.path) || rejected.count(key)) continue;  // double arrivals: once
      auto r = retry.find(key);
      if (r != retry.end() && now() < r->second.next) continue;
      tryOpen(info, key);
    }
    // Forget devices that went away, so they are tried afresh when they come back.
    for (auto it = retry.begin(); it != retry.end();)
      it = keys.count(it->first) ? std::next(it) : retry.erase(it);
    for (auto it = rejected.begin(); it != rejected.end();)
      it = keys.count(*it) ? std::next(it) : rejected.erase(it);
  }

  bool retryDue(Clock::time_point t) const {
    for (const auto& [key, r] : retry)
      if (t >= r.next) return true;
    return false;
  }

  // Says how many reports the queue refused since the last time it said so.
  void reportDrops(OpenDevice& d, DeviceFrame& df) {
    const uint64_t dropped = d.dropped.load();
    df.droppedReports = dropped - d.droppedSaid;
    if (df.droppedReports == 0) return;
    d.droppedSaid = dropped;
    messages.push_back(d.info.path + " (" + d.info.product + "): " +
                       std::to_string(df.droppedReports) + " reports dropped, the queue of " +
                       std::to_string(d.queue.capacity()) + " was full (the UI fell behind)");
  }
};

DeviceManager::DeviceManager(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DeviceManager::~DeviceManager() = default;

Expected<std::unique_ptr<DeviceManager>> DeviceManager::create(const Options& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->backend = options.backend ? options.backend : hidapiBackend();
  if (!impl->backend) return Error{"hidapi: hid_init failed"};
  impl->lastScan = impl->now();
  impl->profiles = loadProfiles(options.profileFolders);
  for (const std::string& p : impl->profiles.problems) impl->messages.push_back(p);
  if (options.useHotplug) {
    Impl* m = impl.get();
    impl->watch = impl->backend->watch([m] { m->rescan = true; });
  }
  return std::unique_ptr<DeviceManager>(new DeviceManager(std::move(impl)));
}

bool DeviceManager::hotplugActive() const {
  return impl_->watch != nullptr;
}

ManagerFrame DeviceManager::poll(double frameSeconds) {
  Impl& m = *impl_;
  const auto now = m.now();
  const bool periodic =
      !m.watch && now - m.lastScan >= std::chrono::duration<double>(m.options.rescanSeconds);
  if (m.rescan.exchange(false)) {
    m.scan();
    // The hidraw node appears a little after the USB arrival: look again shortly.
    if (m.watch) m.followUp = now + std::chrono::milliseconds(500);
  } else if (periodic || m.retryDue(now) || (m.followUp && now >= *m.followUp)) {
    m.followUp.reset();
    m.scan();
  }
  ManagerFrame frame;
  m.raw.clear();
  for (auto it = m.open.begin(); it != m.open.end();) {
    OpenDevice& d = **it;
    // Read the flag before draining: what the thread queued before it failed is delivered.
    const bool failed = d.failed;
    QueuedReport r;
    while (d.queue.pop(r)) {
      if (d.session) d.session->report(r.bytes, r.microseconds);
      m.raw.push_back({d.key, r.microseconds, std::move(r.bytes)});
    }
    DeviceFrame df;
    df.key = d.key;
    df.name = d.info.product;
    if (d.session) {
      df.output = d.session->endFrame(frameSeconds);
      df.events = d.session->frameEvents();
      df.controls = &d.session->decoder().controls();
    }
    m.reportDrops(d, df);
    if (failed) {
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
    if (d->key == key) return d->session ? &d->session->mapper() : nullptr;
  return nullptr;
}

const ReportDescriptor* DeviceManager::descriptorFor(const std::string& key) const {
  for (const auto& d : impl_->open)
    if (d->key == key) return &d->descriptor;
  return nullptr;
}

}  // namespace mimic::hid
