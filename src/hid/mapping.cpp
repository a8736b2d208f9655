#include "mimic/hid/mapping.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "mimic/anim/scene.h"
#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"

namespace mimic::hid {
namespace {

using Json = nlohmann::json;

// "0x0b33" or 2867.
std::optional<uint32_t> readId(JsonReader& r, const Json& obj, const std::string& at,
                               const char* key, bool required, uint32_t max) {
  const std::string p = JsonReader::path(at, key);
  if (!obj.contains(key)) {
    if (required) r.fail(p, "is required");
    return std::nullopt;
  }
  const Json& v = obj[key];
  long long n = -1;
  if (v.is_number_integer()) {
    n = v.get<long long>();
  } else if (v.is_string()) {
    const std::string s = v.get<std::string>();
    char* end = nullptr;
    n = s.empty() ? -1 : std::strtoll(s.c_str(), &end, 0);
    if (s.empty() || *end != '\0') n = -1;
  }
  if (n < 0 || n > (long long)max) {
    r.fail(p, "must be an integer 0.." + std::to_string(max) + " (\"0x0b33\" or 2867)");
    return std::nullopt;
  }
  return uint32_t(n);
}

bool validCommand(const std::string& c) {
  static const char* kPlain[] = {"play_pause", "key_pose",      "record",
                                 "next_bank",  "previous_bank", "learn_mode"};
  for (const char* k : kPlain)
    if (c == k) return true;
  if (c.rfind("preset:", 0) == 0) return c.size() > 7;
  if (c.rfind("bank:", 0) == 0) {
    const std::string n = c.substr(5);
    return !n.empty() && n.size() < 4 && std::all_of(n.begin(), n.end(), ::isdigit) &&
           std::stoi(n) >= 1;
  }
  return false;
}

bool validTarget(const std::string& t) {
  if (t == "playhead") return true;
  if (t.rfind("command:", 0) == 0) return validCommand(t.substr(8));
  const auto target = channelTargetFromString(t);
  return target.has_value();
}

Binding readBinding(JsonReader& r, const Json& b, const std::string& at) {
  Binding out;
  out.path = at;
  if (!b.is_object()) {
    r.fail(at, "must be an object");
    return out;
  }
  out.control = r.string(b, at, "control", "");
  if (b.contains("control") && out.control.empty())
    r.fail(JsonReader::path(at, "control"), "must not be empty");
  out.target = r.string(b, at, "target", "");
  if (b.contains("target") && b["target"].is_string() && !validTarget(out.target))
    r.fail(JsonReader::path(at, "target"),
           "'" + out.target +
               "' is not a target (action:<id>, age, emphasis:<id>, playhead, command:<name> "
               "with play_pause, key_pose, record, preset:<id>, next_bank, previous_bank, "
               "bank:<n>, learn_mode)");
  const std::string mode = r.string(b, at, "mode", "relative", false);
  if (mode == "relative")
    out.mode = BindingMode::Relative;
  else if (mode == "absolute")
    out.mode = BindingMode::Absolute;
  else
    r.fail(JsonReader::path(at, "mode"), "must be \"relative\" or \"absolute\"");
  out.gain = r.number(b, at, "gain", out.gain, false);
  out.acceleration = r.number(b, at, "acceleration", 1.0, false);
  if (!(out.acceleration >= 1.0 && out.acceleration <= 4.0))
    r.fail(JsonReader::path(at, "acceleration"), "must be in [1, 4]");
  if (b.contains("range")) {
    double range[2] = {0, 1};
    if (!r.vector(b["range"], JsonReader::path(at, "range"), 2, range)) {
    } else if (!(range[0] < range[1])) {
      r.fail(JsonReader::path(at, "range"), "must be [low, high] with low < high");
    }
    out.rangeMin = range[0];
    out.rangeMax = range[1];
  } else if (out.target == "age") {
    out.rangeMin = 0.0;
    out.rangeMax = 100.0;
  } else if (out.target == "playhead") {
    out.rangeMin = -1e9;
    out.rangeMax = 1e9;
  } else if (out.target.rfind("emphasis:", 0) == 0) {
    out.rangeMin = 0.0;
    out.rangeMax = 2.0;
  }
  out.invert = r.boolean(b, at, "invert", false, false);
  out.deadZone = r.number(b, at, "dead_zone", 0.0, false);
  if (!(out.deadZone >= 0.0 && out.deadZone < 1.0))
    r.fail(JsonReader::path(at, "dead_zone"), "must be in [0, 1)");
  out.softTakeover = r.boolean(b, at, "soft_takeover", true, false);
  out.optional = r.boolean(b, at, "optional", false, false);
  if (!std::isfinite(out.gain)) r.fail(JsonReader::path(at, "gain"), "must be finite");
  return out;
}

std::vector<Binding> readBindings(JsonReader& r, const Json& obj, const std::string& at,
                                  bool required) {
  std::vector<Binding> out;
  const Json* list = r.array(obj, at, "bindings", required);
  if (!list) return out;
  const std::string p = JsonReader::path(at, "bindings");
  for (size_t i = 0; i < list->size(); ++i)
    out.push_back(readBinding(r, (*list)[i], JsonReader::path(p, i)));
  return out;
}

// Travel after dead zone and invert, in [0, 1] (absolute) or [-1, 1] for centred controls.
double shape(const Binding& b, const Control& c, double n) {
  double x = c.centred ? 2.0 * n - 1.0 : n;
  const double mag = std::max(0.0, std::abs(x) - b.deadZone) / (1.0 - b.deadZone);
  x = std::copysign(std::min(1.0, mag), x);
  if (b.invert) x = c.centred ? -x : 1.0 - x;
  return x;
}

}  // namespace

bool ProfileMatch::matches(const DeviceIdentity& id) const {
  if (vendor && id.vendor != *vendor) return false;
  if (product && id.product != *product) return false;
  if (serial && *serial != id.serial) return false;
  if (interfaceNumber && *interfaceNumber != id.interfaceNumber) return false;
  if (usagePage && *usagePage != id.usagePage) return false;
  if (usage && *usage != id.usage) return false;
  return true;
}

int ProfileMatch::specificity() const {
  return int(vendor.has_value()) * 32 + int(product.has_value()) * 16 +
         int(serial.has_value()) * 8 + int(interfaceNumber.has_value()) * 4 +
         int(usagePage.has_value()) * 2 + int(usage.has_value());
}

Expected<Profile> parseProfile(const std::string& text, const std::string& sourceName) {
  JsonReader r(sourceName);
  Expected<Json> root = r.parse(text);
  if (!root) return root.error();
  if (!root->is_object()) return Error{sourceName + ": a profile must be a JSON object"};
  if (Status s = r.checkFormat(*root, "mimic-hid-profile", 1, "a Mimic HID profile"); !s)
    return s.error();
  Profile p;
  p.source = sourceName;
  p.name = r.string(*root, "", "name", std::filesystem::path(sourceName).stem().string(), false);
  if (const Json* m = r.object(*root, "", "match")) {
    const std::string at = "/match";
    const bool generic = !m->contains("vendor") && !m->contains("product");
    if (auto v = readId(r, *m, at, "vendor", !generic, 0xFFFF)) p.match.vendor = uint16_t(*v);
    if (auto v = readId(r, *m, at, "product", !generic, 0xFFFF)) p.match.product = uint16_t(*v);
    if (generic && !m->contains("usage_page"))
      r.fail(at, "needs vendor and product, or usage_page (and usage) for a generic profile");
    if (m->contains("serial")) p.match.serial = r.string(*m, at, "serial", "");
    if (auto v = readId(r, *m, at, "interface", false, 255)) p.match.interfaceNumber = int(*v);
    if (auto v = readId(r, *m, at, "usage_page", false, 0xFFFF)) p.match.usagePage = uint16_t(*v);
    if (auto v = readId(r, *m, at, "usage", false, 0xFFFF)) p.match.usage = uint16_t(*v);
  }
  p.bindings = readBindings(r, *root, "", !root->contains("banks"));
  if (const Json* banks = r.array(*root, "", "banks", false)) {
    if (banks->size() > 64) r.fail("/banks", "more than 64 banks");
    for (size_t i = 0; i < banks->size() && i < 64; ++i) {
      const std::string at = JsonReader::path("/banks", i);
      const Json& b = (*banks)[i];
      if (!b.is_object()) {
        r.fail(at, "must be an object");
        continue;
      }
      Bank bank;
      bank.name = r.string(b, at, "name", "bank " + std::to_string(i + 1), false);
      bank.bindings = readBindings(r, b, at, true);
      p.banks.push_back(std::move(bank));
    }
  }
  if (!r.ok()) return r.summary();
  return p;
}

Expected<Profile> loadProfile(const std::filesystem::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseProfile(*text, path.string());
}

const Profile* ProfileSet::bestFor(const DeviceIdentity& id) const {
  const Profile* best = nullptr;
  for (const Profile& p : profiles)
    if (p.match.matches(id) && (!best || p.match.specificity() >= best->match.specificity()))
      best = &p;
  return best;
}

ProfileSet loadProfiles(const std::vector<std::filesystem::path>& folders) {
  ProfileSet set;
  for (const std::filesystem::path& folder : folders) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) continue;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      Expected<Profile> p = loadProfile(f);
      if (p)
        set.profiles.push_back(std::move(*p));
      else
        set.problems.push_back(p.error().message);
    }
  }
  return set;
}

std::filesystem::path userProfileFolder() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "mimic" / "devices";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".config" / "mimic" / "devices";
  return {};
}

Expected<Mapper> Mapper::create(const Profile& profile, const std::vector<Control>& controls) {
  Mapper m;
  m.profile_ = profile;
  m.controls_ = controls;
  std::vector<std::string> errors;
  auto bind = [&](std::vector<Binding>& list) {
    std::vector<Bound> layer;
    for (Binding& b : list) {
      int ci = -1;
      for (size_t i = 0; i < controls.size(); ++i)
        if (controls[i].name == b.control) ci = int(i);
      if (ci < 0 && b.optional) continue;
      if (ci < 0) {
        std::string names;
        for (const Control& c : controls) names += (names.empty() ? "" : ", ") + c.name;
        errors.push_back(profile.source + ": " + b.path + "/control: the device has no control '" +
                         b.control + "' (it has " + names + ")");
        continue;
      }
      if (b.mode == BindingMode::Absolute && controls[ci].kind == ControlKind::Relative)
        errors.push_back(profile.source + ": " + b.path + "/mode: '" + b.control +
                         "' is a relative encoder; absolute mode needs a control with end stops");
      layer.push_back({&b, ci});
    }
    m.layers_.push_back(std::move(layer));
  };
  bind(m.profile_.bindings);
  for (Bank& bank : m.profile_.banks) bind(bank.bindings);
  if (!errors.empty()) {
    std::string msg;
    for (const std::string& e : errors) msg += (msg.empty() ? "" : "\n") + e;
    return Error{msg};
  }
  return m;
}

void Mapper::setValue(const std::string& target, double value) {
  values_[target] = value;
  // The value moved under the knobs: absolute ones must catch it again.
  for (auto& [binding, engaged] : engaged_)
    if (binding->target == target) engaged = false;
}

std::optional<double> Mapper::value(const std::string& target) const {
  auto it = values_.find(target);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

void Mapper::setBank(size_t bank) {
  if (profile_.banks.empty()) return;
  bank_ = bank % profile_.banks.size();
  disengageAbsolute();
}

void Mapper::disengageAbsolute() {
  engaged_.clear();
  lastTarget_.clear();
}

std::vector<Mapper::Bound> Mapper::active(int control) const {
  std::vector<Bound> out;
  auto scan = [&](const std::vector<Bound>& layer) {
    for (const Bound& b : layer)
      if (b.control == control) out.push_back(b);
  };
  if (!layers_.empty()) scan(layers_[0]);
  if (layers_.size() > 1 + bank_) scan(layers_[1 + bank_]);
  return out;
}

void Mapper::apply(const Binding& b, const Control& c, const ControlEvent& e, MapperOutput& out) {
  if (b.isCommand()) {
    const bool fire = c.kind == ControlKind::Button ? e.value > 0.5 : e.value != 0.0;
    if (!fire) return;
    const std::string cmd = b.command();
    if (cmd == "next_bank")
      setBank(bank_ + 1);
    else if (cmd == "previous_bank")
      setBank(bank_ + profile_.banks.size() - 1);
    else if (cmd.rfind("bank:", 0) == 0)
      setBank(std::stoul(cmd.substr(5)) - 1);
    else
      out.commands.push_back(cmd);
    return;
  }
  const double current = values_.count(b.target) ? values_[b.target] : b.rangeMin;
  double next = current;
  if (c.kind == ControlKind::Relative) {
    const double d = b.invert ? -e.value : e.value;
    next = current + b.gain * std::copysign(std::pow(std::abs(d), b.acceleration), d);
  } else if (c.kind == ControlKind::Button) {
    if (b.mode == BindingMode::Absolute)
      next = e.value > 0.5 ? b.rangeMax : b.rangeMin;
    else if (e.value > 0.5)
      next = current + (b.invert ? -b.gain : b.gain);
  } else if (b.mode == BindingMode::Relative) {
    deflection_[int(e.control)] = e.value;  // integrated in update()
    return;
  } else {
    const double x = shape(b, c, e.value);
    const double t = c.centred ? 0.5 * (x + 1.0) : x;
    const double target = b.rangeMin + (b.rangeMax - b.rangeMin) * t;
    knob_[&b] = target;
    if (b.softTakeover && !engaged_[&b]) {
      // Engage when the knob reaches the value, or crosses it between two reports.
      const double tol = 0.02 * (b.rangeMax - b.rangeMin);
      auto last = lastTarget_.find(&b);
      const bool crossed =
          last != lastTarget_.end() && (last->second - current) * (target - current) <= 0.0;
      lastTarget_[&b] = target;
      if (!values_.count(b.target) || std::abs(target - current) <= tol || crossed)
        engaged_[&b] = true;
      else
        return;
    }
    next = target;
  }
  next = std::clamp(next, b.rangeMin, b.rangeMax);
  values_[b.target] = next;
  out.changes.push_back({b.target, next});
}

std::vector<Mapper::KnobState> Mapper::knobStates() const {
  std::vector<KnobState> out;
  auto scan = [&](const std::vector<Bound>& layer) {
    for (const Bound& b : layer) {
      const Binding& bd = *b.binding;
      auto k = knob_.find(b.binding);
      if (bd.isCommand() || bd.mode != BindingMode::Absolute || k == knob_.end()) continue;
      auto e = engaged_.find(b.binding);
      const bool engaged = !bd.softTakeover || (e != engaged_.end() && e->second);
      out.push_back({bd.control, bd.target, k->second, engaged});
    }
  };
  if (!layers_.empty()) scan(layers_[0]);
  if (layers_.size() > 1 + bank_) scan(layers_[1 + bank_]);
  return out;
}

MapperOutput Mapper::update(const std::vector<ControlEvent>& events, double seconds) {
  MapperOutput out;
  for (const ControlEvent& e : events) {
    if (e.control >= controls_.size()) continue;
    for (const Bound& b : active(int(e.control))) apply(*b.binding, controls_[e.control], e, out);
  }
  // Rate bindings: an absolute control in relative mode moves its target while deflected.
  for (const auto& [control, travel] : deflection_) {
    if (seconds <= 0.0) continue;
    for (const Bound& b : active(control)) {
      const Binding& bd = *b.binding;
      if (bd.isCommand() || bd.mode != BindingMode::Relative) continue;
      const double deflection = shape(bd, controls_[control], travel);
      if (deflection == 0.0) continue;
      const double current = values_.count(bd.target) ? values_[bd.target] : bd.rangeMin;
      const double next =
          std::clamp(current + bd.gain * deflection * seconds, bd.rangeMin, bd.rangeMax);
      if (next == current) continue;
      values_[bd.target] = next;
      out.changes.push_back({bd.target, next});
    }
  }
  return out;
}

}  // namespace mimic::hid
