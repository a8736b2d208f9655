#include "mimic/hid/controls.h"

#include <algorithm>
#include <map>

namespace mimic::hid {
namespace {

constexpr uint32_t kResolutionMultiplier = makeUsage(usage_page::kGenericDesktop, 0x48);
constexpr size_t kMaxArrayButtons = 256;  // a keyboard's 0..0xFFFF list is not a button box

constexpr Quirk kQuirks[] = {
    {0x0b33, 0x0020, makeUsage(1, 0x37), QuirkFix::CounterToRelative,
     "ShuttleXpress jog wheel: declared Relative, sends an 8-bit wrapping counter"},
    {0x0b33, 0x0020, makeUsage(1, 0x38), QuirkFix::RelativeIsAbsolute,
     "ShuttleXpress shuttle ring: declared Relative, sends its position -7..7"},
    {0x0b33, 0x0030, makeUsage(1, 0x37), QuirkFix::CounterToRelative,
     "ShuttlePRO v2 jog wheel: declared Relative, sends an 8-bit wrapping counter"},
    {0x0b33, 0x0030, makeUsage(1, 0x38), QuirkFix::RelativeIsAbsolute,
     "ShuttlePRO v2 shuttle ring: declared Relative, sends its position -7..7"},
    {0x0b33, 0x0010, makeUsage(1, 0x37), QuirkFix::CounterToRelative,
     "ShuttlePRO jog wheel: declared Relative, sends an 8-bit wrapping counter"},
    {0x0b33, 0x0010, makeUsage(1, 0x38), QuirkFix::RelativeIsAbsolute,
     "ShuttlePRO shuttle ring: declared Relative, sends its position -7..7"},
};

std::string shortName(uint32_t usage) {
  const std::string n = usageName(usage);
  const size_t sep = n.find(" / ");
  const std::string id = n.substr(sep + 3);
  // Unnamed usages keep their page, so two vendor pages do not collide.
  return id.rfind("0x", 0) == 0 ? n : id;
}

bool isAncestorOrSelf(const ReportDescriptor& d, int ancestor, int c) {
  for (; c >= 0; c = d.collections[c].parent)
    if (c == ancestor) return true;
  return ancestor < 0;
}

}  // namespace

const char* toString(ControlKind kind) {
  switch (kind) {
    case ControlKind::Button:
      return "button";
    case ControlKind::Absolute:
      return "absolute";
    case ControlKind::Relative:
      return "relative";
  }
  return "?";
}

std::span<const Quirk> builtInQuirks() {
  return kQuirks;
}

ControlDecoder ControlDecoder::create(ReportDescriptor descriptor, uint16_t vendor,
                                      uint16_t product, std::span<const Quirk> quirks) {
  ControlDecoder dec;
  dec.descriptor_ = std::move(descriptor);
  const ReportDescriptor& d = dec.descriptor_;
  dec.fieldElement_.resize(d.fields.size());
  dec.arrayUsage_.resize(d.fields.size());
  std::map<std::string, int> nameCount;
  auto add = [&](Control c) {
    const int n = ++nameCount[c.name];
    if (n > 1) c.name += " #" + std::to_string(n);
    dec.controls_.push_back(std::move(c));
    return int(dec.controls_.size() - 1);
  };
  for (size_t fi = 0; fi < d.fields.size(); ++fi) {
    const Field& f = d.fields[fi];
    if (f.kind != ReportKind::Input || f.isConstant() || f.isPadding() || f.reportSize > 32)
      continue;
    if (!f.isVariable()) {
      if (f.usageCount() > kMaxArrayButtons) continue;
      for (size_t i = 0; i < f.usageCount(); ++i) {
        Control c;
        c.usage = f.usageAt(i);
        c.name = shortName(c.usage);
        c.field = fi;
        c.reportId = f.reportId;
        dec.arrayUsage_[fi].push_back({c.usage, add(std::move(c))});
      }
      continue;
    }
    dec.fieldElement_[fi].assign(f.reportCount, -1);
    for (uint32_t e = 0; e < f.reportCount; ++e) {
      Control c;
      c.usage = f.elementUsage(e);
      c.name = shortName(c.usage);
      c.field = fi;
      c.reportId = f.reportId;
      c.logicalMin = f.logicalMin;
      c.logicalMax = f.logicalMax;
      const Quirk* quirk = nullptr;
      for (const Quirk& q : quirks)
        if (q.vendor == vendor && q.product == product && q.usage == c.usage) quirk = &q;
      bool relative = f.isRelative();
      bool counter = !relative && (f.flags & field_flag::kWrap);
      if (quirk) {
        c.quirk = quirk->reason;
        relative = quirk->fix == QuirkFix::CounterToRelative;
        counter = quirk->fix == QuirkFix::CounterToRelative;
      }
      // A counter needs at least three values to tell a direction.
      if (int64_t(f.logicalMax) - f.logicalMin < 2) counter = false;
      relative = relative || counter;
      if (f.reportSize == 1 && !relative && f.logicalMax - f.logicalMin == 1) {
        c.kind = ControlKind::Button;
      } else if (relative) {
        c.kind = ControlKind::Relative;
        c.counter = counter;
      } else {
        c.kind = ControlKind::Absolute;
        c.centred = f.logicalMin < 0 && f.logicalMax > 0;
      }
      if (c.kind == ControlKind::Relative)
        for (const Field& m : d.fields)
          if (m.kind == ReportKind::Feature && !m.isPadding() &&
              m.elementUsage(0) == kResolutionMultiplier && m.physicalMax > 1 &&
              isAncestorOrSelf(d, m.collection, f.collection))
            c.multiplier = double(m.physicalMax);
      dec.fieldElement_[fi][e] = add(std::move(c));
    }
  }
  dec.last_.assign(dec.controls_.size(), 0);
  dec.seen_.assign(dec.controls_.size(), false);
  return dec;
}

int ControlDecoder::find(const std::string& name) const {
  for (size_t i = 0; i < controls_.size(); ++i)
    if (controls_[i].name == name) return int(i);
  return -1;
}

Status ControlDecoder::feed(std::span<const uint8_t> report, uint64_t microseconds,
                            std::vector<ControlEvent>* out) {
  Expected<DecodedReport> r = decodeInputReport(descriptor_, report);
  if (!r) return r.error();
  auto emit = [&](int ci, double value, int32_t raw) {
    out->push_back({size_t(ci), controls_[ci].kind, value, raw, microseconds});
  };
  // Array buttons: every usage of the array present in this report is down, the rest up.
  std::vector<int> pressed;
  for (const FieldValue& v : r->values) {
    const Field& f = descriptor_.fields[v.field];
    if (!f.isVariable()) {
      for (const auto& [usage, ci] : arrayUsage_[v.field])
        if (usage == v.usage) pressed.push_back(ci);
      continue;
    }
    const auto& elements = fieldElement_[v.field];
    if (v.element >= elements.size() || elements[v.element] < 0) continue;
    const int ci = elements[v.element];
    const Control& c = controls_[ci];
    const bool first = !seen_[ci];
    const int32_t prev = last_[ci];
    seen_[ci] = true;
    last_[ci] = v.value;
    switch (c.kind) {
      case ControlKind::Button:
        if (first ? v.value != 0 : v.value != prev) emit(ci, v.value != 0 ? 1.0 : 0.0, v.value);
        break;
      case ControlKind::Absolute: {
        if (!v.inRange || (!first && v.value == prev)) break;
        const double span = double(c.logicalMax) - c.logicalMin;
        emit(ci, span > 0 ? (double(v.value) - c.logicalMin) / span : 0.0, v.value);
        break;
      }
      case ControlKind::Relative: {
        double delta = v.value;
        if (c.counter) {
          if (first) break;
          const int64_t m = int64_t(c.logicalMax) - c.logicalMin + 1;
          int64_t d = (int64_t(v.value) - prev) % m;
          if (d < 0) d += m;
          if (d > m / 2) d -= m;  // the shortest way round
          delta = double(d);
        }
        if (delta != 0.0) emit(ci, delta / c.multiplier, v.value);
        break;
      }
    }
  }
  for (size_t fi = 0; fi < arrayUsage_.size(); ++fi) {
    if (arrayUsage_[fi].empty() || descriptor_.fields[fi].reportId != r->reportId) continue;
    for (const auto& [usage, ci] : arrayUsage_[fi]) {
      const bool down = std::find(pressed.begin(), pressed.end(), ci) != pressed.end();
      if (down != (last_[ci] != 0)) emit(ci, down ? 1.0 : 0.0, down ? 1 : 0);
      last_[ci] = down ? 1 : 0;
      seen_[ci] = true;
    }
  }
  return {};
}

void coalesce(std::vector<ControlEvent>& events) {
  std::vector<ControlEvent> out;
  out.reserve(events.size());
  for (const ControlEvent& e : events) {
    if (e.kind == ControlKind::Button) {
      out.push_back(e);
      continue;
    }
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const ControlEvent& o) { return o.control == e.control; });
    if (it == out.end()) {
      out.push_back(e);
    } else if (e.kind == ControlKind::Relative) {
      it->value += e.value;
      it->raw = e.raw;
      it->microseconds = e.microseconds;
    } else {
      *it = e;
    }
  }
  events = std::move(out);
}

}  // namespace mimic::hid
