#include "mimic/hid/device_record.h"

#include <cstdio>
#include <thread>

#include "mimic/hid/device_manager.h"
#include "mimic/hid/recording.h"
#include "mimic/util/atomic_file.h"

namespace mimic::hid {

bool DeviceSelector::matches(const DeviceInfo& info) const {
  if (path) return info.path == *path;
  return info.identity.vendor == vendor && info.identity.product == product;
}

Expected<DeviceSelector> parseDeviceSelector(const std::string& text) {
  DeviceSelector s;
  if (text.rfind("/dev/", 0) == 0) {
    s.path = text;
    return s;
  }
  unsigned vid = 0, pid = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%x:%x%c", &vid, &pid, &tail) != 2 || vid > 0xffff || pid > 0xffff)
    return Error{"must be VID:PID in hex (0b33:0020) or a /dev/hidrawN path, not '" + text + "'"};
  s.vendor = uint16_t(vid);
  s.product = uint16_t(pid);
  return s;
}

Status RecordOptions::validate() const {
  if (out.empty()) return Error{"record: no output file"};
  if (!(seconds >= 0.0)) return Error{"record: seconds must be >= 0"};
  if (!(pollSeconds > 0.0)) return Error{"record: pollSeconds must be > 0"};
  return {};
}

Expected<RecordSummary> recordDevice(const RecordOptions& options) {
  if (Status s = options.validate(); !s) return s.error();
  const std::shared_ptr<HidBackend> backend = options.backend ? options.backend : hidapiBackend();
  if (!backend) return Error{"hidapi: hid_init failed"};
  auto clock = [&] { return options.clock ? options.clock() : std::chrono::steady_clock::now(); };
  auto say = [&](const std::string& m) {
    if (options.report) options.report(m);
  };
  std::optional<DeviceInfo> info;
  for (const DeviceInfo& d : enumerateDevices(*backend, true))
    if (options.device.matches(d)) {
      info = d;
      break;
    }
  if (!info) {
    char id[16];
    std::snprintf(id, sizeof id, "%04x:%04x", options.device.vendor, options.device.product);
    return Error{"no HID device " + options.device.path.value_or(id) + " (see mimic hid list)"};
  }
  if (!info->canOpen) return Error{info->whyNot};
  Expected<std::vector<uint8_t>> desc = backend->reportDescriptor(info->path);
  if (!desc) return desc.error();
  HidRecording rec;
  rec.name = info->manufacturer.empty() ? info->product : info->manufacturer + " " + info->product;
  rec.bus = info->bus ? info->bus : 3;  // BUS_USB when the backend does not say
  rec.vendor = info->identity.vendor;
  rec.product = info->identity.product;
  rec.descriptor = *desc;

  DeviceManager::Options mo;
  mo.useHotplug = false;
  mo.decode = false;  // the recording is the raw reports
  mo.backend = backend;
  mo.clock = options.clock;
  const std::string path = info->path;
  mo.filter = [path](const DeviceInfo& d) { return d.path == path; };
  Expected<std::unique_ptr<DeviceManager>> manager = DeviceManager::create(mo);
  if (!manager) return manager.error();
  say("recording " + path + " (" + rec.name + ")");
  const auto start = clock();
  const auto limit = std::chrono::duration<double>(options.seconds);
  std::optional<uint64_t> t0;
  RecordSummary summary;
  while (!summary.removed) {
    const ManagerFrame frame = (*manager)->poll(options.pollSeconds);
    for (const std::string& m : frame.messages) {
      say(m);
      if (m.rfind("removed ", 0) == 0) summary.removed = true;
    }
    for (const DeviceManager::RawReport& r : (*manager)->lastRawReports()) {
      if (!t0) t0 = r.microseconds;
      rec.events.push_back({r.microseconds - *t0, r.bytes});
    }
    if (options.seconds > 0 && clock() - start >= limit) break;
    if (options.stop && options.stop()) break;
    if (!summary.removed)
      std::this_thread::sleep_for(std::chrono::duration<double>(options.pollSeconds));
  }
  const std::string text =
      serializeHidRecording(rec, {"recorded by mimic hid record from " + path, rec.name});
  if (Status s = writeFileAtomically(options.out, text); !s) return s.error();
  summary.path = path;
  summary.name = rec.name;
  summary.events = rec.events.size();
  return summary;
}

}  // namespace mimic::hid
