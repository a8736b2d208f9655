// mimic hid: USB HID dial and button boxes (docs/devices.md).
//   mimic hid decode FILE.hid [--json]   the recording's descriptor and every event decoded
//   mimic hid replay FILE.hid --profile P --scene S --out S2   a recorded session as keys
//   mimic hid list [--json]              devices, identities, whether they can be opened
//   mimic hid record --device VID:PID --out FILE.hid [--seconds N]
// Exit codes: 0 ok, 1 unreadable file, 2 usage or a bad recording / descriptor.
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include "command.h"

#include "mimic/hid/device_manager.h"
#include "mimic/hid/device_record.h"
#include "mimic/hid/mapping.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/report_descriptor.h"
#include "mimic/hid/session.h"
#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic::app {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::string hex4(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", v);
  return buf;
}

Json fieldJson(const hid::Field& f) {
  Json usages = Json::array();
  for (const hid::UsageRange& r : f.usages) {
    if (r.min == r.max)
      usages.push_back(hid::usageName(r.min));
    else
      usages.push_back(hid::usageName(r.min) + " .. " + hid::usageName(r.max));
  }
  Json j = {{"report_id", f.reportId},
            {"bit_offset", f.bitOffset},
            {"size", f.reportSize},
            {"count", f.reportCount},
            {"flags", hid::flagsToString(f.flags)},
            {"usage_page",
             f.usages.empty() ? Json(nullptr) : Json(hex4(hid::usagePage(f.usages[0].min)))},
            {"usages", usages},
            {"logical", {f.logicalMin, f.logicalMax}},
            {"physical", {f.physicalMin, f.physicalMax}}};
  if (f.unit) j["unit"] = hex4(f.unit);
  if (f.unitExponent) j["unit_exponent"] = f.unitExponent;
  return j;
}

Json descriptorJson(const hid::ReportDescriptor& d) {
  Json reports = Json::array();
  for (const hid::Report& r : d.reports) {
    Json fields = Json::array();
    for (const hid::Field& f : d.fields)
      if (f.kind == r.kind && f.reportId == r.id) fields.push_back(fieldJson(f));
    reports.push_back({{"kind", hid::toString(r.kind)},
                       {"id", r.id},
                       {"bytes", r.bytes(d.usesReportIds)},
                       {"fields", fields}});
  }
  return {{"bytes", d.bytes.size()},
          {"report_ids", d.usesReportIds},
          {"collections", d.collections.size()},
          {"reports", reports}};
}

void printDescriptor(const hid::ReportDescriptor& d) {
  std::cout << "descriptor: " << d.bytes.size() << " bytes, " << d.collections.size()
            << " collections, " << (d.usesReportIds ? "report ids" : "no report ids") << "\n";
  for (const hid::Report& r : d.reports) {
    std::cout << "  " << hid::toString(r.kind) << " report " << int(r.id) << ": "
              << r.bytes(d.usesReportIds) << " bytes\n";
    for (const hid::Field& f : d.fields) {
      if (f.kind != r.kind || f.reportId != r.id) continue;
      std::cout << "    bit " << f.bitOffset << ": " << f.reportCount << " x " << f.reportSize
                << " bits, " << hid::flagsToString(f.flags);
      if (f.isPadding()) {
        std::cout << ", padding\n";
        continue;
      }
      std::cout << ", logical " << f.logicalMin << ".." << f.logicalMax;
      if (f.physicalMin != f.logicalMin || f.physicalMax != f.logicalMax)
        std::cout << ", physical " << f.physicalMin << ".." << f.physicalMax;
      if (f.unit) std::cout << ", unit " << hex4(f.unit) << " exp " << f.unitExponent;
      std::cout << ", page " << hex4(hid::usagePage(f.usages[0].min)) << ":";
      for (const hid::UsageRange& u : f.usages) {
        std::cout << " " << hid::usageName(u.min).substr(hid::usageName(u.min).find(" / ") + 3);
        if (u.max != u.min)
          std::cout << ".." << hid::usageName(u.max).substr(hid::usageName(u.max).find(" / ") + 3);
      }
      std::cout << "\n";
    }
  }
}

int runDecode(const std::string& file, bool json) {
  const char* cmd = "hid decode";
  Expected<std::string> text = readFile(file);
  if (!text) return fail(cmd, text.error().message);
  Expected<hid::HidRecording> rec = hid::parseHidRecording(*text, file);
  if (!rec) return fail(cmd, rec.error().message, kExitUsage);
  Expected<hid::ReportDescriptor> desc = hid::parseReportDescriptor(rec->descriptor);
  if (!desc) return fail(cmd, file + ": R: descriptor " + desc.error().message, kExitUsage);
  Json events = Json::array();
  if (!json) {
    char id[64];
    std::snprintf(id, sizeof id, "%04x:%04x", rec->vendor, rec->product);
    std::cout << file << ": " << (rec->name.empty() ? "(unnamed)" : rec->name) << ", bus "
              << rec->bus << ", " << id << ", " << rec->events.size() << " events\n";
    printDescriptor(*desc);
    std::cout << "events:\n";
  }
  size_t bad = 0;
  for (const hid::HidEvent& e : rec->events) {
    const double t = e.microseconds / 1e6;
    Expected<hid::DecodedReport> r = hid::decodeInputReport(*desc, e.bytes);
    if (!r) ++bad;
    if (json) {
      Json ev = {{"time", t}};
      if (!r) {
        ev["error"] = r.error().message;
      } else {
        ev["report_id"] = r->reportId;
        Json values = Json::array();
        for (const hid::FieldValue& v : r->values)
          values.push_back({{"usage", hid::usageName(v.usage)}, {"value", v.value}});
        ev["values"] = values;
      }
      events.push_back(ev);
      continue;
    }
    char ts[32];
    std::snprintf(ts, sizeof ts, "%10.6f", t);
    std::cout << "  " << ts;
    if (!r) {
      std::cout << "  error: " << r.error().message << "\n";
      continue;
    }
    if (desc->usesReportIds) std::cout << "  report " << int(r->reportId);
    for (const hid::FieldValue& v : r->values) {
      const std::string name = hid::usageName(v.usage);
      std::cout << "  " << name.substr(name.find(" / ") + 3) << "=" << v.value;
    }
    std::cout << "\n";
  }
  if (json) {
    Json out = {{"file", file},
                {"name", rec->name},
                {"bus", rec->bus},
                {"vendor", hex4(rec->vendor)},
                {"product", hex4(rec->product)},
                {"descriptor", descriptorJson(*desc)},
                {"events", events},
                {"bad_events", bad}};
    std::cout << out.dump(2) << "\n";
  }
  return kExitOk;
}

struct ReplayArgs {
  std::string file, profile, scene, out;
  int startFrame = 0;
  bool startGiven = false;
  double tolerance = 0.005;
  bool json = false;
};

int runReplay(const ReplayArgs& a) {
  const char* cmd = "hid replay";
  Expected<std::string> text = readFile(a.file);
  if (!text) return fail(cmd, text.error().message);
  Expected<hid::HidRecording> rec = hid::parseHidRecording(*text, a.file);
  if (!rec) return fail(cmd, rec.error().message, kExitUsage);
  Expected<std::string> profileText = readFile(a.profile);
  if (!profileText) return fail(cmd, profileText.error().message);
  Expected<hid::Profile> profile = hid::parseProfile(*profileText, a.profile);
  if (!profile) return fail(cmd, profile.error().message, kExitUsage);
  hid::DeviceIdentity id;
  id.vendor = rec->vendor;
  id.product = rec->product;
  if (profile->match.vendor &&
      (*profile->match.vendor != id.vendor ||
       (profile->match.product && *profile->match.product != id.product))) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s is a profile for %04x:%04x, %s was recorded from %04x:%04x",
                  a.profile.c_str(), *profile->match.vendor, profile->match.product.value_or(0),
                  a.file.c_str(), id.vendor, id.product);
    return fail(cmd, buf, kExitUsage);
  }
  Expected<std::string> sceneText = readFile(a.scene);
  if (!sceneText) return fail(cmd, sceneText.error().message);
  Expected<Scene> scene = parseScene(*sceneText, a.scene, fs::path(a.scene).parent_path());
  if (!scene) return fail(cmd, scene.error().message, kExitUsage);
  WrinkleMask loaded;
  if (!scene->face.mask.empty()) {
    Expected<WrinkleMask> m = loadMask(scene->face.mask);
    if (!m) return fail(cmd, a.scene + ": /face/mask: " + m.error().message);
    loaded = std::move(m).value();
  }
  const WrinkleMask& mask = scene->face.mask.empty() ? referenceMask() : loaded;
  hid::ReplayOptions options;
  options.startAtSceneStart = !a.startGiven;
  options.startFrame = a.startFrame;
  if (!(a.tolerance > 0.0 && a.tolerance < 1.0))
    return fail(cmd, "--tolerance must be in (0, 1)", kExitUsage);
  options.take.tolerance = a.tolerance;
  Expected<hid::ReplaySummary> r = hid::replayIntoScene(*rec, *profile, *scene, options);
  if (!r) return fail(cmd, a.file + ": " + r.error().message, kExitUsage);
  std::vector<std::string> actions, wrinkles;
  for (const FacialAction& x : mask.actions) actions.push_back(x.id);
  for (const Wrinkle& w : mask.wrinkles) wrinkles.push_back(w.id);
  if (Status s = validateSceneTargets(*scene, actions, wrinkles, a.profile); !s)
    return fail(cmd, s.error().message + " (a binding names a channel the scene's mask lacks)",
                kExitUsage);
  if (Status s = saveScene(a.out, *scene); !s) return fail(cmd, s.error().message);
  Json channels = Json::object();
  for (const auto& [target, n] : r->samples)
    channels[target] = {{"samples", n}, {"keys", r->keys.at(target)}};
  if (a.json) {
    std::cout << Json{{"recording", a.file},
                      {"profile", profile->name},
                      {"out", a.out},
                      {"events", r->events},
                      {"bad_reports", r->badReports},
                      {"frames", {r->firstFrame, r->lastFrame}},
                      {"channels", channels},
                      {"commands", r->commands}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << a.file << ": " << r->events << " events through " << profile->name << ", frames "
            << r->firstFrame << ".." << r->lastFrame << " -> " << a.out << "\n";
  for (const auto& [target, n] : r->samples)
    std::cout << "  " << target << ": " << n << " samples -> " << r->keys.at(target) << " keys\n";
  if (!r->commands.empty()) {
    std::cout << "  commands:";
    for (const std::string& c : r->commands) std::cout << " " << c;
    std::cout << "\n";
  }
  if (r->badReports)
    std::cout << "  " << r->badReports << " reports the descriptor does not declare\n";
  return kExitOk;
}

int runList(bool json) {
  const std::vector<hid::DeviceInfo> devices = hid::enumerateDevices(true);
  if (json) {
    Json list = Json::array();
    for (const hid::DeviceInfo& d : devices) {
      Json j = {{"path", d.path},
                {"vendor", hex4(d.identity.vendor)},
                {"product", hex4(d.identity.product)},
                {"serial", d.identity.serial},
                {"interface", d.identity.interfaceNumber},
                {"usage_page", hex4(d.identity.usagePage)},
                {"usage", hex4(d.identity.usage)},
                {"manufacturer", d.manufacturer},
                {"name", d.product},
                {"can_open", d.canOpen}};
      if (!d.canOpen) j["why_not"] = d.whyNot;
      list.push_back(j);
    }
    std::cout << Json{{"devices", list}}.dump(2) << "\n";
    return kExitOk;
  }
  if (devices.empty()) std::cout << "no HID devices (hidraw)\n";
  for (const hid::DeviceInfo& d : devices) {
    char id[32];
    std::snprintf(id, sizeof id, "%04x:%04x", d.identity.vendor, d.identity.product);
    std::cout << d.path << "  " << id << "  " << d.manufacturer << " " << d.product << "  serial '"
              << d.identity.serial << "' interface " << d.identity.interfaceNumber << "  usage "
              << hid::usageName(hid::makeUsage(d.identity.usagePage, d.identity.usage)) << "\n    "
              << (d.canOpen ? "can be opened" : "cannot be opened: " + d.whyNot) << "\n";
  }
  return kExitOk;
}

std::atomic<bool> gStopRecording{false};
extern "C" void onSigint(int) {
  gStopRecording = true;
}

struct RecordArgs {
  std::string device;  // VID:PID, or a /dev/hidrawN path
  std::string out;
  double seconds = 0.0;  // 0: until Ctrl-C
};

int runRecord(const RecordArgs& a) {
  const char* cmd = "hid record";
  Expected<hid::DeviceSelector> device = hid::parseDeviceSelector(a.device);
  if (!device) return fail(cmd, "--device " + device.error().message, kExitUsage);
  if (!(a.seconds >= 0.0)) return fail(cmd, "--seconds must be >= 0", kExitUsage);
  hid::RecordOptions options;
  options.device = *device;
  options.out = a.out;
  options.seconds = a.seconds;
  options.stop = [] { return gStopRecording.load(); };
  options.report = [](const std::string& m) { std::cerr << m << "\n"; };
  if (a.seconds == 0) std::cerr << "Ctrl-C stops\n";
  std::signal(SIGINT, onSigint);
  Expected<hid::RecordSummary> r = hid::recordDevice(options);
  std::signal(SIGINT, SIG_DFL);
  if (!r) return fail(cmd, r.error().message);
  std::cerr << a.out << ": " << r->events << " events\n";
  return kExitOk;
}

}  // namespace

void addHidCommand(CLI::App& app, CommandList& commands) {
  CLI::App* hid = app.add_subcommand("hid", "USB HID dial and button boxes (docs/devices.md)");
  hid->require_subcommand(1);

  auto decodeFile = std::make_shared<std::string>();
  auto decodeJson = std::make_shared<bool>(false);
  CLI::App* decode = hid->add_subcommand(
      "decode", "Print a hid-recorder file's parsed descriptor and every event decoded");
  decode->add_option("file", *decodeFile, "hid-recorder text file (.hid)")->required();
  decode->add_flag("--json", *decodeJson, "JSON output");
  commands.push_back({decode, [=] { return runDecode(*decodeFile, *decodeJson); }});

  auto listJson = std::make_shared<bool>(false);
  CLI::App* list = hid->add_subcommand(
      "list", "HID devices with identity, usage and whether they can be opened");
  list->add_flag("--json", *listJson, "JSON output");
  commands.push_back({list, [=] { return runList(*listJson); }});

  auto rec = std::make_shared<RecordArgs>();
  CLI::App* record = hid->add_subcommand(
      "record", "Record a device's descriptor and input reports as a hid-recorder file");
  record->add_option("--device", rec->device, "VID:PID (hex) or /dev/hidrawN")->required();
  record->add_option("--out", rec->out, "hid-recorder file to write (atomically)")->required();
  record->add_option("--seconds", rec->seconds, "stop after this long (default: Ctrl-C)");
  commands.push_back({record, [=] { return runRecord(*rec); }});

  auto ra = std::make_shared<ReplayArgs>();
  CLI::App* replay = hid->add_subcommand(
      "replay", "Feed a hid-recorder file through a profile into a scene's channels as one take");
  replay->add_option("file", ra->file, "hid-recorder text file (.hid)")->required();
  replay->add_option("--profile", ra->profile, "mapping profile (data/devices/*.json)")->required();
  replay->add_option("--scene", ra->scene, "scene to record into (.mimic)")->required();
  replay->add_option("--out", ra->out, "scene to write (atomically; may be --scene)")->required();
  replay
      ->add_option("--start-frame", ra->startFrame,
                   "frame of the recording's time 0 "
                   "(default: the scene's first frame)")
      ->each([ra](const std::string&) { ra->startGiven = true; });
  replay->add_option("--tolerance", ra->tolerance,
                     "key reduction tolerance, fraction of each channel's range (0.005)");
  replay->add_flag("--json", ra->json, "JSON summary");
  commands.push_back({replay, [ra] { return runReplay(*ra); }});
}

}  // namespace mimic::app
