#include "mimic/hid/report_descriptor.h"

#include <algorithm>
#include <cstdio>
#include <optional>

namespace mimic::hid {
namespace {

std::string hex(uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

Error errorAt(size_t offset, const std::string& message) {
  return Error{"byte " + std::to_string(offset) + ": " + message};
}

// The item data as HID sends it: little-endian, 0, 1, 2 or 4 bytes.
uint32_t unsignedData(std::span<const uint8_t> d) {
  uint32_t v = 0;
  for (size_t i = 0; i < d.size(); ++i) v |= uint32_t(d[i]) << (8 * i);
  return v;
}

int32_t signedData(std::span<const uint8_t> d) {
  const uint32_t v = unsignedData(d);
  switch (d.size()) {
    case 1:
      return int8_t(v);
    case 2:
      return int16_t(v);
    case 4:
      return int32_t(v);
    default:
      return 0;
  }
}

struct GlobalState {
  uint16_t usagePage = 0;
  int32_t logicalMin = 0;
  int32_t logicalMax = 0;
  uint32_t logicalMaxRaw = 0;
  size_t logicalMaxSize = 0;
  int32_t physicalMin = 0;
  int32_t physicalMax = 0;
  int32_t unitExponent = 0;
  uint32_t unit = 0;
  uint32_t reportSize = 0;
  uint32_t reportId = 0;
  uint32_t reportCount = 0;
};

// A local usage as written: 16-bit ones take the usage page in effect at the main item.
struct PendingUsage {
  uint32_t value = 0;
  bool extended = false;
};

struct LocalState {
  std::vector<PendingUsage> usages;  // single usages, and ranges flattened to (min, max) pairs
  std::vector<std::pair<PendingUsage, PendingUsage>> ranges;
  std::vector<int> order;  // +i: usages[i], -(i+1): ranges[i]
  std::optional<PendingUsage> usageMin;
  std::optional<PendingUsage> usageMax;
  size_t usageMinOffset = 0;
  size_t count = 0;  // usages listed so far, ranges expanded
  void clear() { *this = LocalState{}; }
};

uint32_t resolve(PendingUsage u, uint16_t page) {
  return u.extended ? u.value : makeUsage(page, uint16_t(u.value));
}

class Parser {
 public:
  explicit Parser(std::span<const uint8_t> bytes) : in_(bytes) {}

  Expected<ReportDescriptor> run() {
    if (in_.size() > kMaxDescriptorBytes)
      return Error{"descriptor is " + std::to_string(in_.size()) + " bytes, over the limit of " +
                   std::to_string(kMaxDescriptorBytes)};
    out_.bytes.assign(in_.begin(), in_.end());
    size_t pos = 0;
    while (pos < in_.size()) {
      const size_t at = pos;
      const uint8_t prefix = in_[pos++];
      if (prefix == 0xFE) {  // long item: size, tag, data
        if (in_.size() - pos < 2) return errorAt(at, "long item header is truncated");
        const size_t size = in_[pos];
        pos += 2;
        if (in_.size() - pos < size)
          return errorAt(at, "long item declares " + std::to_string(size) + " data bytes, " +
                                 std::to_string(in_.size() - pos) + " remain");
        pos += size;
        ++out_.longItems;
        continue;
      }
      static constexpr size_t kSizes[4] = {0, 1, 2, 4};
      const size_t size = kSizes[prefix & 3];
      if (in_.size() - pos < size)
        return errorAt(at, "item " + hex(prefix, 2) + " declares " + std::to_string(size) +
                               " data bytes, " + std::to_string(in_.size() - pos) + " remain");
      const std::span<const uint8_t> data = in_.subspan(pos, size);
      pos += size;
      const uint8_t type = (prefix >> 2) & 3;
      const uint8_t tag = prefix >> 4;
      Status s;
      switch (type) {
        case 0:
          s = mainItem(at, tag, data);
          break;
        case 1:
          s = globalItem(at, tag, data);
          break;
        case 2:
          s = localItem(at, tag, data);
          break;
        default:
          s = errorAt(at, "item " + hex(prefix, 2) + " has the reserved type 3");
          break;
      }
      if (!s) return s.error();
    }
    if (!stack_.empty())
      return Error{"end of descriptor: " + std::to_string(stack_.size()) +
                   " collection(s) left open"};
    return std::move(out_);
  }

 private:
  Status mainItem(size_t at, uint8_t tag, std::span<const uint8_t> data) {
    const uint32_t value = unsignedData(data);
    Status s;
    switch (tag) {
      case 0x8:
        s = field(at, ReportKind::Input, value);
        break;
      case 0x9:
        s = field(at, ReportKind::Output, value);
        break;
      case 0xB:
        s = field(at, ReportKind::Feature, value);
        break;
      case 0xA:
        s = openCollection(at, uint8_t(value));
        break;
      case 0xC:
        if (stack_.empty())
          s = errorAt(at, "End Collection without an open collection");
        else
          stack_.pop_back();
        break;
      default:
        s = errorAt(at, "unknown main item tag " + hex(tag, 1));
        break;
    }
    local_.clear();
    return s;
  }

  Status openCollection(size_t at, uint8_t type) {
    if (stack_.size() >= kMaxCollectionDepth)
      return errorAt(at, "collections nested deeper than " + std::to_string(kMaxCollectionDepth));
    Collection c;
    c.type = type;
    if (!local_.order.empty()) {
      const int first = local_.order.front();
      c.usage = first >= 0 ? resolve(local_.usages[first], global_.usagePage)
                           : resolve(local_.ranges[-first - 1].first, global_.usagePage);
    }
    c.parent = stack_.empty() ? -1 : stack_.back();
    stack_.push_back(int(out_.collections.size()));
    out_.collections.push_back(c);
    return {};
  }

  Report& reportFor(ReportKind kind, uint8_t id) {
    for (Report& r : out_.reports)
      if (r.kind == kind && r.id == id) return r;
    out_.reports.push_back(Report{kind, id, 0});
    return out_.reports.back();
  }

  Status field(size_t at, ReportKind kind, uint32_t flags) {
    if (local_.usageMin || local_.usageMax)
      return errorAt(at, "Usage Minimum without Usage Maximum (or the reverse) before this " +
                             std::string(toString(kind)) + " item");
    if (global_.reportSize == 0 && global_.reportCount != 0)
      return errorAt(at, std::string(toString(kind)) + " item with Report Size 0");
    if (out_.usesReportIds && global_.reportId == 0)
      return errorAt(at, std::string(toString(kind)) +
                             " item before any Report ID in a descriptor that uses report ids");
    Field f;
    f.kind = kind;
    f.reportId = uint8_t(global_.reportId);
    f.reportSize = global_.reportSize;
    f.reportCount = global_.reportCount;
    f.flags = flags & 0x1FF;
    f.logicalMin = global_.logicalMin;
    // A positive range written in too few bytes (Logical Maximum 0xFF in one byte) means 255:
    // the maximum is unsigned unless the minimum is negative, as in the Linux HID core.
    f.logicalMax = global_.logicalMin < 0 ? global_.logicalMax : int32_t(global_.logicalMaxRaw);
    if (global_.logicalMin >= 0 && global_.logicalMaxRaw > uint32_t(INT32_MAX))
      f.logicalMax = INT32_MAX;
    if (f.logicalMin > f.logicalMax && f.reportCount > 0 && !(flags & field_flag::kConstant))
      return errorAt(at, "Logical Minimum " + std::to_string(f.logicalMin) +
                             " is above Logical Maximum " + std::to_string(f.logicalMax));
    if (global_.physicalMin == 0 && global_.physicalMax == 0) {
      f.physicalMin = f.logicalMin;
      f.physicalMax = f.logicalMax;
    } else {
      f.physicalMin = global_.physicalMin;
      f.physicalMax = global_.physicalMax;
    }
    f.unit = global_.unit;
    f.unitExponent = global_.unitExponent;
    f.collection = stack_.empty() ? -1 : stack_.back();
    for (int o : local_.order) {
      if (o >= 0) {
        const uint32_t u = resolve(local_.usages[o], global_.usagePage);
        f.usages.push_back({u, u});
      } else {
        const auto& r = local_.ranges[-o - 1];
        f.usages.push_back(
            {resolve(r.first, global_.usagePage), resolve(r.second, global_.usagePage)});
        if (f.usages.back().min > f.usages.back().max)
          return errorAt(at, "usage range " + hex(f.usages.back().min, 8) + ".." +
                                 hex(f.usages.back().max, 8) +
                                 " has its minimum above its "
                                 "maximum");
      }
    }
    Report& report = reportFor(kind, f.reportId);
    f.bitOffset = report.bits;
    const uint64_t bits = uint64_t(report.bits) + uint64_t(f.reportSize) * f.reportCount;
    if (bits > kMaxReportBytes * 8)
      return errorAt(at, std::string(toString(kind)) + " report " + std::to_string(f.reportId) +
                             " grows to " + std::to_string((bits + 7) / 8) +
                             " bytes, over the HID limit of " + std::to_string(kMaxReportBytes));
    report.bits = uint32_t(bits);
    if (f.reportCount > 0) out_.fields.push_back(std::move(f));
    return {};
  }

  Status globalItem(size_t at, uint8_t tag, std::span<const uint8_t> data) {
    const uint32_t u = unsignedData(data);
    const int32_t s = signedData(data);
    switch (tag) {
      case 0x0:
        if (u > 0xFFFF) return errorAt(at, "Usage Page " + hex(u, 8) + " is over 16 bits");
        global_.usagePage = uint16_t(u);
        break;
      case 0x1:
        global_.logicalMin = s;
        break;
      case 0x2:
        global_.logicalMax = s;
        global_.logicalMaxRaw = u;
        break;
      case 0x3:
        global_.physicalMin = s;
        break;
      case 0x4:
        global_.physicalMax = s;
        break;
      case 0x5:
        // A 4-bit two's complement nibble in the spec; some devices write a full signed byte.
        global_.unitExponent = u < 16 ? (u < 8 ? int32_t(u) : int32_t(u) - 16) : s;
        break;
      case 0x6:
        global_.unit = u;
        break;
      case 0x7:
        if (u > kMaxReportSizeBits)
          return errorAt(at, "Report Size " + std::to_string(u) + " is over the HID limit of " +
                                 std::to_string(kMaxReportSizeBits) + " bits");
        global_.reportSize = u;
        break;
      case 0x8:
        if (u == 0 || u > 255)
          return errorAt(at, "Report ID " + std::to_string(u) + " is outside 1..255");
        if (!out_.usesReportIds && !out_.reports.empty())
          return errorAt(at, "Report ID after fields that had none");
        out_.usesReportIds = true;
        global_.reportId = u;
        break;
      case 0x9:
        if (u > kMaxReportCount)
          return errorAt(at, "Report Count " + std::to_string(u) + " is over the limit of " +
                                 std::to_string(kMaxReportCount));
        global_.reportCount = u;
        break;
      case 0xA:
        if (pushed_.size() >= kMaxGlobalStack)
          return errorAt(at, "Push nested deeper than " + std::to_string(kMaxGlobalStack));
        pushed_.push_back(global_);
        break;
      case 0xB:
        if (pushed_.empty()) return errorAt(at, "Pop without a Push");
        global_ = pushed_.back();
        pushed_.pop_back();
        break;
      default:
        return errorAt(at, "unknown global item tag " + hex(tag, 1));
    }
    return {};
  }

  Status addUsage(size_t at, std::vector<PendingUsage>* list, PendingUsage u) {
    if (local_.count >= kMaxUsages)
      return errorAt(at, "more than " + std::to_string(kMaxUsages) + " usages for one item");
    ++local_.count;
    local_.order.push_back(int(local_.usages.size()));
    list->push_back(u);
    return {};
  }

  Status localItem(size_t at, uint8_t tag, std::span<const uint8_t> data) {
    const PendingUsage u{unsignedData(data), data.size() == 4};
    switch (tag) {
      case 0x0:
        return addUsage(at, &local_.usages, u);
      case 0x1:
        local_.usageMin = u;
        local_.usageMinOffset = at;
        break;
      case 0x2:
        local_.usageMax = u;
        break;
      case 0x3:
      case 0x4:
      case 0x5:
      case 0x7:
      case 0x8:
      case 0x9:
      case 0xA:
        break;  // designators, strings and delimiters do not change the report layout
      default:
        return errorAt(at, "unknown local item tag " + hex(tag, 1));
    }
    if (local_.usageMin && local_.usageMax) {
      // Both halves of a range take the page of whichever carries one (HID 1.11 6.2.2.8).
      PendingUsage lo = *local_.usageMin, hi = *local_.usageMax;
      if (lo.extended && !hi.extended) hi = {(lo.value & 0xFFFF0000u) | hi.value, true};
      if (hi.extended && !lo.extended) lo = {(hi.value & 0xFFFF0000u) | lo.value, true};
      const uint32_t n = lo.value <= hi.value ? hi.value - lo.value + 1 : 0;
      if (n == 0)
        return errorAt(at, "Usage Minimum " + hex(lo.value, 4) + " is above Usage Maximum " +
                               hex(hi.value, 4));
      if (n > kMaxUsages || local_.count + n > kMaxUsages)
        return errorAt(at, "usage range of " + std::to_string(n) + " usages makes more than " +
                               std::to_string(kMaxUsages) + " for one item");
      local_.count += n;
      local_.order.push_back(-int(local_.ranges.size()) - 1);
      local_.ranges.push_back({lo, hi});
      local_.usageMin.reset();
      local_.usageMax.reset();
    }
    return {};
  }

  std::span<const uint8_t> in_;
  ReportDescriptor out_;
  GlobalState global_;
  std::vector<GlobalState> pushed_;
  LocalState local_;
  std::vector<int> stack_;  // open collections
};

}  // namespace

const char* toString(ReportKind kind) {
  switch (kind) {
    case ReportKind::Input:
      return "Input";
    case ReportKind::Output:
      return "Output";
    case ReportKind::Feature:
      return "Feature";
  }
  return "?";
}

std::string usagePageName(uint16_t page) {
  switch (page) {
    case 0x01:
      return "Generic Desktop";
    case 0x02:
      return "Simulation";
    case 0x05:
      return "Game";
    case 0x06:
      return "Generic Device";
    case 0x07:
      return "Keyboard";
    case 0x08:
      return "LED";
    case 0x09:
      return "Button";
    case 0x0C:
      return "Consumer";
    case 0x0D:
      return "Digitizer";
    default:
      break;
  }
  if (page >= 0xFF00) return "Vendor " + hex(page, 4);
  return "Page " + hex(page, 4);
}

std::string usageName(uint32_t usage) {
  const uint16_t page = usagePage(usage), id = usageId(usage);
  std::string name;
  if (page == usage_page::kGenericDesktop) {
    switch (id) {
      case 0x01:
        name = "Pointer";
        break;
      case 0x02:
        name = "Mouse";
        break;
      case 0x04:
        name = "Joystick";
        break;
      case 0x05:
        name = "Gamepad";
        break;
      case 0x06:
        name = "Keyboard";
        break;
      case 0x08:
        name = "Multi-axis Controller";
        break;
      case 0x30:
        name = "X";
        break;
      case 0x31:
        name = "Y";
        break;
      case 0x32:
        name = "Z";
        break;
      case 0x33:
        name = "Rx";
        break;
      case 0x34:
        name = "Ry";
        break;
      case 0x35:
        name = "Rz";
        break;
      case 0x36:
        name = "Slider";
        break;
      case 0x37:
        name = "Dial";
        break;
      case 0x38:
        name = "Wheel";
        break;
      case 0x39:
        name = "Hat Switch";
        break;
      case 0x48:
        name = "Resolution Multiplier";
        break;
      default:
        break;
    }
  } else if (page == usage_page::kButton) {
    name = id == 0 ? "No Button" : "Button " + std::to_string(id);
  } else if (page == usage_page::kConsumer) {
    switch (id) {
      case 0x01:
        name = "Consumer Control";
        break;
      case 0xB5:
        name = "Scan Next Track";
        break;
      case 0xB6:
        name = "Scan Previous Track";
        break;
      case 0xCD:
        name = "Play/Pause";
        break;
      case 0xE0:
        name = "Volume";
        break;
      case 0xE9:
        name = "Volume Increment";
        break;
      case 0xEA:
        name = "Volume Decrement";
        break;
      case 0x238:
        name = "AC Pan";
        break;
      default:
        break;
    }
  }
  if (name.empty()) name = hex(id, 4);
  return usagePageName(page) + " / " + name;
}

std::string flagsToString(uint32_t flags) {
  using namespace field_flag;
  std::string s = flags & kConstant ? "Const" : "Data";
  s += flags & kVariable ? ",Var" : ",Arr";
  s += flags & kRelative ? ",Rel" : ",Abs";
  if (flags & kWrap) s += ",Wrap";
  if (flags & kNonLinear) s += ",NonLin";
  if (flags & kNoPreferred) s += ",NoPref";
  if (flags & kNullState) s += ",Null";
  if (flags & kVolatile) s += ",Vol";
  if (flags & kBufferedBytes) s += ",Buff";
  return s;
}

size_t Field::usageCount() const {
  size_t n = 0;
  for (const UsageRange& r : usages) n += size_t(r.max - r.min) + 1;
  return n;
}

uint32_t Field::usageAt(size_t i) const {
  for (const UsageRange& r : usages) {
    const size_t n = size_t(r.max - r.min) + 1;
    if (i < n) return r.min + uint32_t(i);
    i -= n;
  }
  assert(false && "usage index out of range");
  return 0;
}

uint32_t Field::elementUsage(uint32_t element) const {
  const size_t n = usageCount();
  assert(n > 0);
  return usageAt(std::min<size_t>(element, n - 1));
}

const Report* ReportDescriptor::findReport(ReportKind kind, uint8_t id) const {
  for (const Report& r : reports)
    if (r.kind == kind && r.id == id) return &r;
  return nullptr;
}

Expected<ReportDescriptor> parseReportDescriptor(std::span<const uint8_t> bytes) {
  return Parser(bytes).run();
}

uint32_t extractBits(std::span<const uint8_t> data, uint32_t bitOffset, uint32_t bits) {
  assert(bits <= 32 && (uint64_t(bitOffset) + bits + 7) / 8 <= data.size());
  uint64_t v = 0;
  const uint32_t first = bitOffset / 8, shift = bitOffset % 8;
  const uint32_t last = (bitOffset + bits + 7) / 8;  // one past the last byte touched
  for (uint32_t i = first; i < last; ++i) v |= uint64_t(data[i]) << (8 * (i - first));
  v >>= shift;
  return bits == 32 ? uint32_t(v) : uint32_t(v & ((uint64_t(1) << bits) - 1));
}

Expected<DecodedReport> decodeInputReport(const ReportDescriptor& descriptor,
                                          std::span<const uint8_t> report) {
  DecodedReport out;
  std::span<const uint8_t> data = report;
  if (descriptor.usesReportIds) {
    if (report.empty()) return Error{"empty report"};
    out.reportId = report[0];
    data = report.subspan(1);
  }
  const Report* layout = descriptor.findReport(ReportKind::Input, out.reportId);
  if (!layout)
    return Error{descriptor.usesReportIds ? "input report id " + std::to_string(out.reportId) +
                                                " is not in the descriptor"
                                          : std::string("the descriptor declares no input report")};
  const size_t need = layout->bytes(descriptor.usesReportIds);
  if (report.size() < need)
    return Error{"input report " + std::to_string(out.reportId) + " is " +
                 std::to_string(report.size()) + " bytes, the descriptor declares " +
                 std::to_string(need)};
  for (size_t fi = 0; fi < descriptor.fields.size(); ++fi) {
    const Field& f = descriptor.fields[fi];
    if (f.kind != ReportKind::Input || f.reportId != out.reportId) continue;
    if (f.isConstant() || f.isPadding() || f.reportSize > 32) continue;
    for (uint32_t e = 0; e < f.reportCount; ++e) {
      uint32_t raw = extractBits(data, f.bitOffset + e * f.reportSize, f.reportSize);
      int32_t v = int32_t(raw);
      if (f.isSigned() && f.reportSize < 32 && (raw >> (f.reportSize - 1)) & 1)
        v = int32_t(raw | ~((uint32_t(1) << f.reportSize) - 1));
      if (f.isVariable()) {
        FieldValue fv{fi, e, f.elementUsage(e), v, v >= f.logicalMin && v <= f.logicalMax};
        out.values.push_back(fv);
      } else {
        // An array slot holds an index into the usage list, offset by the logical minimum;
        // anything outside it is an empty slot.
        const int64_t index = int64_t(v) - f.logicalMin;
        if (v < f.logicalMin || v > f.logicalMax || index >= int64_t(f.usageCount())) continue;
        out.values.push_back(FieldValue{fi, e, f.usageAt(size_t(index)), 1, true});
      }
    }
  }
  return out;
}

}  // namespace mimic::hid
