#pragma once
// HID report descriptors (USB HID 1.11, section 6.2.2) and input reports: a parser and a
// decoder, pure code with no I/O, for the knob, dial and button boxes of issue 8.
//
// parseReportDescriptor() reads the item stream (short items: main, global, local; long
// items are skipped), with Push/Pop, report ids, usage pages, usages (16-bit ones take the
// usage page in effect at their main item, 32-bit "extended" ones carry their own page),
// usage ranges, logical and physical ranges, unit and unit exponent, report size and count,
// and the main item flags (constant, variable/array, relative/absolute, wrap, null state...).
// The result lists every report per kind (input, output, feature) with its id and size, and
// every field with its bit offset inside its report (counted after the report id byte).
//
// Limits are those of the Linux HID core, so that anything accepted here a kernel accepts
// too: a descriptor of at most 4096 bytes, report size <= 256 bits, report count <= 12288,
// report ids 1..255, a report of at most 16384 bytes, usage lists <= 12288 entries, at most
// 16 pushed global states and 64 nested collections. Anything else (a truncated item, an
// absurd size, an unbalanced collection, a pop with nothing pushed, a usage range whose
// minimum exceeds its maximum) is an Error naming the byte offset of the item, e.g.
// "byte 14: Report Size 300 is over the HID limit of 256 bits". The parser never reads past
// the end of its input.
//
// decodeInputReport() turns one input report as hidraw delivers it (with its report id byte
// first when the descriptor uses report ids) into field values: one per element of a
// variable field (with its usage), one per non-empty slot of an array field (the usage the
// slot selects). Values of fields up to 32 bits are sign-extended when the field's logical
// minimum is negative, as the Linux HID core does. A short report or an unknown report id is
// an Error.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic::hid {

inline constexpr size_t kMaxDescriptorBytes = 4096;
inline constexpr uint32_t kMaxReportSizeBits = 256;
inline constexpr uint32_t kMaxReportCount = 12288;
inline constexpr size_t kMaxReportBytes = 16384;
inline constexpr size_t kMaxUsages = 12288;
inline constexpr size_t kMaxGlobalStack = 16;
inline constexpr size_t kMaxCollectionDepth = 64;

enum class ReportKind { Input, Output, Feature };
const char* toString(ReportKind kind);

// A 32-bit usage: page in the high 16 bits, id in the low 16 (HID "extended usage").
inline constexpr uint32_t makeUsage(uint16_t page, uint16_t id) {
  return (uint32_t(page) << 16) | id;
}
inline constexpr uint16_t usagePage(uint32_t usage) {
  return uint16_t(usage >> 16);
}
inline constexpr uint16_t usageId(uint32_t usage) {
  return uint16_t(usage & 0xFFFF);
}

namespace usage_page {
inline constexpr uint16_t kGenericDesktop = 0x01;
inline constexpr uint16_t kSimulation = 0x02;
inline constexpr uint16_t kKeyboard = 0x07;
inline constexpr uint16_t kLed = 0x08;
inline constexpr uint16_t kButton = 0x09;
inline constexpr uint16_t kConsumer = 0x0C;
}  // namespace usage_page

// "Generic Desktop / Dial", "Button / Button 3", "Vendor 0xFF00 / 0x0001".
std::string usagePageName(uint16_t page);
std::string usageName(uint32_t usage);

// Main item data bits (HID 1.11, 6.2.2.5).
namespace field_flag {
inline constexpr uint32_t kConstant = 1u << 0;
inline constexpr uint32_t kVariable = 1u << 1;
inline constexpr uint32_t kRelative = 1u << 2;
inline constexpr uint32_t kWrap = 1u << 3;
inline constexpr uint32_t kNonLinear = 1u << 4;
inline constexpr uint32_t kNoPreferred = 1u << 5;
inline constexpr uint32_t kNullState = 1u << 6;
inline constexpr uint32_t kVolatile = 1u << 7;
inline constexpr uint32_t kBufferedBytes = 1u << 8;
}  // namespace field_flag
// "Data,Var,Rel,Wrap" style, as hid-tools prints it.
std::string flagsToString(uint32_t flags);

struct UsageRange {
  uint32_t min = 0;  // extended usages, min <= max
  uint32_t max = 0;
  bool operator==(const UsageRange&) const = default;
};

struct Field {
  ReportKind kind = ReportKind::Input;
  uint8_t reportId = 0;     // 0 when the descriptor uses no report ids
  uint32_t bitOffset = 0;   // from the start of the report's data (after the id byte)
  uint32_t reportSize = 0;  // bits per element, 1..256
  uint32_t reportCount = 0;
  uint32_t flags = 0;              // field_flag bits
  std::vector<UsageRange> usages;  // in declaration order; empty for padding
  int32_t logicalMin = 0;
  int32_t logicalMax = 0;
  int32_t physicalMin = 0;  // equal to the logical range when both were 0, as HID 1.11 says
  int32_t physicalMax = 0;
  uint32_t unit = 0;
  int32_t unitExponent = 0;
  int collection = -1;  // innermost enclosing collection, index into collections; -1: none

  bool isConstant() const { return flags & field_flag::kConstant; }
  bool isVariable() const { return flags & field_flag::kVariable; }
  bool isRelative() const { return flags & field_flag::kRelative; }
  bool isPadding() const { return usages.empty(); }
  bool isSigned() const { return logicalMin < 0; }
  // The number of usages the ranges hold.
  size_t usageCount() const;
  // The i-th usage of the list, for i < usageCount().
  uint32_t usageAt(size_t i) const;
  // The usage of element i of a variable field (the last usage repeats, HID 1.11 6.2.2.8).
  uint32_t elementUsage(uint32_t element) const;
};

struct Collection {
  uint8_t type = 0;  // 0 physical, 1 application, 2 logical, 3 report, ...
  uint32_t usage = 0;
  int parent = -1;
};

struct Report {
  ReportKind kind = ReportKind::Input;
  uint8_t id = 0;
  uint32_t bits = 0;  // data bits, without the id byte
  // Bytes as hidraw delivers the report: the id byte (when ids are used) plus the data.
  size_t bytes(bool usesReportIds) const { return (bits + 7) / 8 + (usesReportIds ? 1 : 0); }
};

struct ReportDescriptor {
  std::vector<uint8_t> bytes;  // the raw descriptor
  bool usesReportIds = false;
  std::vector<Collection> collections;
  std::vector<Field> fields;    // in declaration order
  std::vector<Report> reports;  // in order of first appearance
  size_t longItems = 0;         // skipped long items

  const Report* findReport(ReportKind kind, uint8_t id) const;
};

Expected<ReportDescriptor> parseReportDescriptor(std::span<const uint8_t> bytes);

struct FieldValue {
  size_t field = 0;      // index into ReportDescriptor::fields
  uint32_t element = 0;  // element index within the field
  uint32_t usage = 0;
  int32_t value = 0;    // sign-extended when the field is signed; 1 for an array slot
  bool inRange = true;  // false: outside the logical range (a null state)
};

struct DecodedReport {
  uint8_t reportId = 0;
  std::vector<FieldValue> values;  // padding and constant fields are left out
};

Expected<DecodedReport> decodeInputReport(const ReportDescriptor& descriptor,
                                          std::span<const uint8_t> report);

// Bits [bitOffset, bitOffset + bits) of `data`, little-endian as HID packs them, bits <= 32.
// Precondition: the range lies inside data.
uint32_t extractBits(std::span<const uint8_t> data, uint32_t bitOffset, uint32_t bits);

}  // namespace mimic::hid
