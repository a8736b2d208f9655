#include "mimic/hid/live_input.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "mimic/anim/scene.h"
#include "mimic/hid/session.h"
#include "mimic/hid/virtual_device.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
extern const char* const kEmbeddedVirtualDialBoxProfile;
}

namespace mimic::hid {

struct LiveInput::Device {
  std::string key, name;
  DeviceIdentity identity;
  ReportDescriptor descriptor;
  Profile profile;  // empty bindings when the device has none
  bool hasProfile = false;
  std::optional<DeviceSession> session;
  std::map<uint8_t, std::vector<uint8_t>> lastReport;  // per report id
  std::vector<LiveControlView> views;
  std::vector<std::string> targets;  // every non-command target the profile binds
  // Learn mode: where each control was when learning began, and relative travel since.
  std::vector<double> learnBase;
  std::vector<bool> learnSeen;
  std::vector<double> learnTravel;
};

namespace {

std::string hex4(uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

std::vector<std::string> boundTargets(const Profile& p) {
  std::vector<std::string> out;
  auto add = [&](const std::vector<Binding>& list) {
    for (const Binding& b : list)
      if (!b.isCommand() && std::find(out.begin(), out.end(), b.target) == out.end())
        out.push_back(b.target);
  };
  add(p.bindings);
  for (const Bank& bank : p.banks) add(bank.bindings);
  return out;
}

// The range and step learn mode gives a new binding of `target`.
struct TargetScale {
  double lo = 0.0, hi = 1.0;
  double perDetent = 0.02;  // relative encoders
  double perSecond = 1.0;   // rate bindings, at full deflection
};

TargetScale scaleFor(const std::string& target, const LiveState& state) {
  if (target == "age") return {0.0, 100.0, 1.0, 40.0};
  if (target == "playhead")
    return {double(state.frameStart), double(std::max(state.frameEnd, state.frameStart + 1)), 1.0,
            48.0};
  if (target.rfind("emphasis:", 0) == 0) return {0.0, 2.0, 0.05, 2.0};
  return {};
}

bool underFolder(const std::filesystem::path& file, const std::filesystem::path& folder) {
  if (folder.empty() || file.empty()) return false;
  std::error_code ec;
  const auto a = std::filesystem::weakly_canonical(file.parent_path(), ec);
  const auto b = std::filesystem::weakly_canonical(folder, ec);
  return !ec && a == b;
}

void removeControl(nlohmann::json& list, const std::string& control) {
  if (!list.is_array()) return;
  nlohmann::json kept = nlohmann::json::array();
  for (const auto& b : list)
    if (!(b.is_object() && b.contains("control") && b["control"] == control)) kept.push_back(b);
  list = std::move(kept);
}

}  // namespace

Status LiveInputOptions::validate() const {
  if (!(learnAbsoluteThreshold > 0.0 && learnAbsoluteThreshold < 1.0))
    return Error{"learn threshold must be in (0, 1) of a control's travel"};
  if (!(learnRelativeDetents > 0.0)) return Error{"learn detents must be > 0"};
  return {};
}

LiveInput::LiveInput(LiveInput&&) noexcept = default;
LiveInput& LiveInput::operator=(LiveInput&&) noexcept = default;
LiveInput::~LiveInput() = default;

Expected<LiveInput> LiveInput::create(const LiveInputOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  LiveInput in;
  in.options_ = options;
  in.profiles_ = loadProfiles(options.profileFolders);
  return in;
}

const std::vector<std::string>& LiveInput::profileProblems() const {
  return profiles_.problems;
}

Status LiveInput::attach(const std::string& key, const std::string& name,
                         std::span<const uint8_t> descriptor, const DeviceIdentity& identity,
                         const Profile* fallback) {
  Expected<ReportDescriptor> desc = parseReportDescriptor(descriptor);
  if (!desc) return Error{name + ": report descriptor: " + desc.error().message};
  return attach(key, name, std::move(*desc), identity, fallback);
}

Status LiveInput::attach(const std::string& key, const std::string& name,
                         ReportDescriptor descriptor, const DeviceIdentity& identity,
                         const Profile* fallback) {
  auto d = std::make_unique<Device>();
  d->key = key;
  d->name = name;
  d->identity = identity;
  d->descriptor = std::move(descriptor);
  const Profile* p = profiles_.bestFor(identity);
  if (!p) p = fallback;
  Status result;
  if (p) {
    Expected<DeviceSession> s = DeviceSession::create(d->descriptor, identity, *p);
    if (s) {
      d->session.emplace(std::move(*s));
      d->profile = *p;
      d->hasProfile = true;
    } else {
      result = Error{s.error().message + " (" + name + " attached without its profile)"};
    }
  }
  if (!d->session) {
    Expected<DeviceSession> s = DeviceSession::create(d->descriptor, identity, Profile{});
    if (!s) return s.error();
    d->session.emplace(std::move(*s));
  }
  d->targets = boundTargets(d->profile);
  for (const Control& c : d->session->decoder().controls()) {
    LiveControlView v;
    v.name = c.name;
    v.kind = c.kind;
    d->views.push_back(v);
  }
  detach(key);
  devices_.push_back(std::move(d));
  return result;
}

void LiveInput::detach(const std::string& key) {
  devices_.erase(std::remove_if(devices_.begin(), devices_.end(),
                                [&](const auto& d) { return d->key == key; }),
                 devices_.end());
}

bool LiveInput::attached(const std::string& key) const {
  for (const auto& d : devices_)
    if (d->key == key) return true;
  return false;
}

std::vector<std::string> LiveInput::keys() const {
  std::vector<std::string> out;
  for (const auto& d : devices_) out.push_back(d->key);
  return out;
}

void LiveInput::report(const std::string& key, std::span<const uint8_t> bytes,
                       uint64_t microseconds) {
  for (auto& d : devices_) {
    if (d->key != key) continue;
    const size_t before = d->session->badReports();
    d->session->report(bytes, microseconds);
    if (d->session->badReports() == before && !bytes.empty())
      d->lastReport[d->descriptor.usesReportIds ? bytes[0] : uint8_t(0)] =
          std::vector<uint8_t>(bytes.begin(), bytes.end());
    return;
  }
}

Status LiveInput::inject(const std::string& key, const std::string& control, int32_t raw) {
  Device* d = nullptr;
  for (auto& x : devices_)
    if (x->key == key) d = x.get();
  if (!d) {
    std::string known;
    for (const auto& x : devices_) known += (known.empty() ? "" : ", ") + x->key;
    return Error{"no device '" + key + "' (attached: " + (known.empty() ? "none" : known) + ")"};
  }
  const std::vector<Control>& controls = d->session->decoder().controls();
  const int ci = d->session->decoder().find(control);
  if (ci < 0) {
    std::string names;
    for (const Control& c : controls) names += (names.empty() ? "" : ", ") + c.name;
    return Error{d->name + " has no control '" + control + "' (it has " + names + ")"};
  }
  const Control& c = controls[size_t(ci)];
  if (!d->descriptor.fields[c.field].isVariable())
    return Error{control + " is a slot of an array field; only variable fields can be injected"};
  auto elementOf = [&](size_t i) {
    uint32_t e = 0;
    for (size_t j = 0; j < i; ++j)
      if (controls[j].field == controls[i].field) ++e;
    return e;
  };
  auto last = d->lastReport.find(c.reportId);
  std::vector<uint8_t> bytes;
  if (last != d->lastReport.end()) {
    bytes = last->second;
  } else {
    Expected<std::vector<uint8_t>> blank = blankInputReport(d->descriptor, c.reportId);
    if (!blank) return blank.error();
    bytes = std::move(*blank);
  }
  // Only the injected control moves: other encoders report no movement (counters keep
  // their last value, which is no movement for them).
  for (size_t j = 0; j < controls.size(); ++j)
    if (controls[j].reportId == c.reportId && controls[j].kind == ControlKind::Relative &&
        !controls[j].counter && int(j) != ci &&
        d->descriptor.fields[controls[j].field].isVariable())
      if (Status st = setFieldValue(d->descriptor, controls[j].field, elementOf(j), 0, bytes); !st)
        return st;
  if (Status st = setFieldValue(d->descriptor, c.field, elementOf(size_t(ci)), raw, bytes); !st)
    return Error{d->name + ": " + control + ": " + st.error().message};
  report(key, bytes, clockUs_);
  return {};
}

void LiveInput::switchBank(const std::string& command) {
  for (auto& d : devices_) {
    Mapper& m = d->session->mapper();
    if (m.bankCount() == 0) continue;
    if (command == "next_bank")
      m.setBank(m.bank() + 1);
    else if (command == "previous_bank")
      m.setBank(m.bank() + m.bankCount() - 1);
    else if (command.rfind("bank:", 0) == 0)
      m.setBank(size_t(std::max(1, std::atoi(command.c_str() + 5)) - 1));
  }
}

void LiveInput::beginLearn(const std::string& target) {
  learning_ = target;
  for (auto& d : devices_) {
    const size_t n = d->views.size();
    d->learnBase.assign(n, 0.0);
    d->learnSeen.assign(n, false);
    d->learnTravel.assign(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      d->learnBase[i] = d->views[i].value;
      d->learnSeen[i] = d->views[i].seen;
    }
  }
}

void LiveInput::cancelLearn() {
  learning_.reset();
}

const std::optional<std::string>& LiveInput::learning() const {
  return learning_;
}

void LiveInput::startTake() {
  recording_ = true;
  touched_.clear();
  takeValues_.clear();
  recorder_ = TakeRecorder{};
}

bool LiveInput::recording() const {
  return recording_;
}

std::unique_ptr<SceneTake> LiveInput::finishTake(const TakeOptions& options) {
  recording_ = false;
  touched_.clear();
  takeValues_.clear();
  if (recorder_.empty()) return nullptr;
  return recorder_.finish(options);
}

std::optional<LearnResult> LiveInput::detect(Device& d, const LiveState& state, LiveFrame& out) {
  if (d.learnBase.size() != d.views.size()) {  // attached while learning
    d.learnBase.assign(d.views.size(), 0.0);
    d.learnSeen.assign(d.views.size(), false);
    d.learnTravel.assign(d.views.size(), 0.0);
  }
  const bool command = learning_->rfind("command:", 0) == 0;
  const std::vector<Control>& controls = d.session->decoder().controls();
  for (const ControlEvent& e : d.session->frameEvents()) {
    const size_t c = e.control;
    if (c >= controls.size()) continue;
    bool moved = false;
    switch (controls[c].kind) {
      case ControlKind::Button:
        moved = command && e.value > 0.5;
        break;
      case ControlKind::Relative:
        d.learnTravel[c] += e.value;
        moved = !command && std::abs(d.learnTravel[c]) >= options_.learnRelativeDetents;
        break;
      case ControlKind::Absolute:
        if (!d.learnSeen[c]) {  // its first report: where it rests, not a movement
          d.learnSeen[c] = true;
          d.learnBase[c] = e.value;
          break;
        }
        moved = !command && std::abs(e.value - d.learnBase[c]) >= options_.learnAbsoluteThreshold;
        break;
    }
    if (!moved) continue;
    Expected<LearnResult> r = learn(d, c, state);
    if (!r) {
      out.messages.push_back("learn: " + r.error().message);
      learning_.reset();
      return std::nullopt;
    }
    return *r;
  }
  return std::nullopt;
}

Expected<LearnResult> LiveInput::learn(Device& d, size_t control, const LiveState& state) {
  const Control c = d.session->decoder().controls()[control];  // a copy: the session is rebuilt
  const std::string target = *learning_;
  LearnResult r;
  r.device = d.name;
  r.control = c.name;
  r.target = target;
  nlohmann::json b = {{"control", c.name}, {"target", target}};
  if (target.rfind("command:", 0) != 0) {
    const TargetScale s = scaleFor(target, state);
    if (c.kind == ControlKind::Relative) {
      b["mode"] = "relative";
      b["gain"] = s.perDetent;
    } else if (c.centred) {
      // A spring-return ring or stick: its deflection is a rate.
      r.rate = true;
      b["mode"] = "relative";
      b["gain"] = s.perSecond;
      b["dead_zone"] = 0.1;
    } else {
      r.mode = BindingMode::Absolute;
      b["mode"] = "absolute";
      b["range"] = {s.lo, s.hi};
      b["soft_takeover"] = true;
    }
    if (target != "playhead") {
      // Keep the range the shipped targets use when the profile gives none.
      if (!b.contains("range") && target == "age") b["range"] = {0.0, 100.0};
    } else if (!b.contains("range")) {
      b["range"] = {s.lo, s.hi};
    }
  }

  // The profile to extend: the device's own when it lives in the user's folder, else a copy of
  // the shipped one (or a new one for a device without).
  const std::filesystem::path source = d.hasProfile ? d.profile.source : "";
  nlohmann::json root;
  std::filesystem::path out;
  std::error_code ec;
  if (d.hasProfile && std::filesystem::is_regular_file(source, ec)) {
    Expected<std::string> text = readFile(source);
    if (!text) return text.error();
    root = nlohmann::json::parse(*text, nullptr, false);
    if (root.is_discarded()) return Error{source.string() + ": not JSON any more"};
    out =
        underFolder(source, options_.userFolder) ? source : options_.userFolder / source.filename();
  } else if (d.hasProfile && d.key == VirtualDialBox::key()) {
    root = nlohmann::json::parse(kEmbeddedVirtualDialBoxProfile, nullptr, false);
    out = options_.userFolder / "mimic_virtual_dial_box.json";
  } else {
    root = {{"format", "mimic-hid-profile"},
            {"version", 1},
            {"name", d.name + " (learned)"},
            {"match", {{"vendor", hex4(d.identity.vendor)}, {"product", hex4(d.identity.product)}}},
            {"bindings", nlohmann::json::array()}};
    char file[64];
    std::snprintf(file, sizeof file, "device_%04x_%04x.json", d.identity.vendor,
                  d.identity.product);
    out = options_.userFolder / file;
  }
  if (options_.userFolder.empty())
    return Error{"no user profile folder (set $XDG_CONFIG_HOME or $HOME) to save the binding in"};
  if (!root.contains("bindings")) root["bindings"] = nlohmann::json::array();
  removeControl(root["bindings"], c.name);
  const size_t bank = d.session->mapper().bank();
  if (root.contains("banks") && root["banks"].is_array() && bank < root["banks"].size() &&
      root["banks"][bank].is_object())
    removeControl(root["banks"][bank]["bindings"], c.name);
  root["bindings"].push_back(b);
  const std::string text = root.dump(2) + "\n";

  // Check before writing: the new profile must parse and fit the device.
  Expected<Profile> profile = parseProfile(text, out.string());
  if (!profile) return profile.error();
  Expected<DeviceSession> session = DeviceSession::create(d.descriptor, d.identity, *profile);
  if (!session) return session.error();
  std::filesystem::create_directories(options_.userFolder, ec);
  if (ec) return Error{options_.userFolder.string() + ": " + ec.message()};
  if (Status st = writeFileAtomically(out, text); !st) return st.error();

  // The user's copy now wins for this identity, now and when the device comes back.
  auto& list = profiles_.profiles;
  list.erase(std::remove_if(list.begin(), list.end(),
                            [&](const Profile& p) { return p.source == out.string(); }),
             list.end());
  list.push_back(*profile);
  d.session.emplace(std::move(*session));
  d.session->mapper().setBank(bank);
  // The new session learns where the controls are (a held ring's deflection, counters'
  // references) from the last reports; what that maps to is dropped, so nothing fires twice.
  for (const auto& [id, bytes] : d.lastReport) d.session->report(bytes, clockUs_);
  (void)d.session->endFrame(0.0);
  d.profile = std::move(*profile);
  d.hasProfile = true;
  d.targets = boundTargets(d.profile);
  r.savedTo = out;
  const char* how = r.rate                            ? "as a rate"
                    : c.kind == ControlKind::Relative ? "as an encoder"
                    : r.mode == BindingMode::Absolute ? "absolute, soft takeover"
                                                      : "as a button";
  r.message = "learned: " + d.name + " " + c.name + " -> " + target + " (" + how + "), saved to " +
              out.string();
  learning_.reset();
  return r;
}

LiveFrame LiveInput::update(const LiveState& state, double seconds) {
  LiveFrame out;
  clockUs_ += uint64_t(std::max(0.0, seconds) * 1e6);
  for (auto& dp : devices_) {
    Device& d = *dp;
    Mapper& m = d.session->mapper();
    // The document's values feed the mapper where they moved under it.
    for (const std::string& t : d.targets) {
      if (recording_ && touched_.count(t)) continue;
      const std::optional<double> mine = m.value(t);
      if (t == "playhead") {
        if (!mine || std::lround(*mine) != state.frame) m.setValue(t, state.frame);
        continue;
      }
      const std::optional<double> doc = state.value ? state.value(t) : std::nullopt;
      if (doc && (!mine || std::abs(*mine - *doc) > 1e-12)) m.setValue(t, *doc);
    }
    MapperOutput mapped = d.session->endFrame(seconds);
    for (const ControlEvent& e : d.session->frameEvents()) {
      if (e.control >= d.views.size()) continue;
      LiveControlView& v = d.views[e.control];
      v.value = e.kind == ControlKind::Relative ? v.value + e.value : e.value;
      v.raw = e.raw;
      v.seen = true;
    }
    if (learning_) {
      if (std::optional<LearnResult> r = detect(d, state, out)) {
        out.messages.push_back(r->message);
        out.learned = std::move(r);
      }
      continue;  // while learning, devices move nothing
    }
    for (const ParameterChange& c : mapped.changes) {
      out.changes.push_back(c);
      if (recording_ && channelTargetFromString(c.target)) {
        touched_.insert(c.target);
        takeValues_[c.target] = c.value;
      }
    }
    out.commands.insert(out.commands.end(), mapped.commands.begin(), mapped.commands.end());
  }
  if (recording_ && state.playing)
    for (const std::string& t : touched_) recorder_.add(t, state.time, takeValues_[t]);
  return out;
}

std::vector<LiveDeviceView> LiveInput::devices() const {
  std::vector<LiveDeviceView> out;
  for (const auto& dp : devices_) {
    const Device& d = *dp;
    const Mapper& m = d.session->mapper();
    LiveDeviceView v;
    v.key = d.key;
    v.name = d.name;
    v.profile = d.hasProfile ? d.profile.name : "";
    v.bankIndex = m.bank();
    v.bankCount = m.bankCount();
    if (v.bankCount > 0) v.bank = d.profile.banks[v.bankIndex].name;
    v.badReports = d.session->badReports();
    v.controls = d.views;
    for (LiveControlView& c : v.controls) {
      c.bound.clear();
      auto add = [&](const std::vector<Binding>& list) {
        for (const Binding& b : list)
          if (b.control == c.name) c.bound += (c.bound.empty() ? "" : ", ") + b.target;
      };
      add(d.profile.bindings);
      if (v.bankCount > 0) add(d.profile.banks[v.bankIndex].bindings);
    }
    v.knobs = m.knobStates();
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Mapper::KnobState> LiveInput::knobsFor(const std::string& target) const {
  std::vector<Mapper::KnobState> out;
  for (const auto& d : devices_)
    for (const Mapper::KnobState& k : d->session->mapper().knobStates())
      if (k.target == target) out.push_back(k);
  return out;
}

}  // namespace mimic::hid
