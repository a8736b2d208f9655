// The HID report descriptor parser and input report decoder (report_descriptor.h): layouts
// of real and constructed descriptors checked field by field, decoding against values packed
// by hand, and malformed descriptors rejected with a message naming the byte.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "mimic/hid/recording.h"
#include "mimic/hid/report_descriptor.h"

namespace mimic::hid {
namespace {

using Bytes = std::vector<uint8_t>;

ReportDescriptor parseOk(const Bytes& b) {
  Expected<ReportDescriptor> d = parseReportDescriptor(b);
  EXPECT_TRUE(d.ok()) << (d ? "" : d.error().message);
  return d ? *d : ReportDescriptor{};
}

std::string parseError(const Bytes& b) {
  Expected<ReportDescriptor> d = parseReportDescriptor(b);
  EXPECT_FALSE(d.ok());
  return d ? "" : d.error().message;
}

// A gamepad with two report ids: report 1 has a hat switch (4 bits, null state), 4 padding
// bits, X/Y signed 16-bit with a physical range and unit, and 12 buttons; report 2 a
// keyboard-style array of 2 slots over Button 1..8 plus a 32-bit extended Consumer usage.
const Bytes kGamepad = {
    0x05, 0x01, 0x09, 0x05, 0xa1, 0x01,  // Generic Desktop, Gamepad, Collection
                                         // (Application)
    0x85, 0x01,                          //  Report ID 1
    0x09, 0x39, 0x15, 0x00, 0x25, 0x07, 0x35, 0x00, 0x46, 0x3b, 0x01,  // Hat 0..7, phys
                                                                       // 0..315
    0x65, 0x14, 0x75, 0x04, 0x95, 0x01, 0x81, 0x42,                    // unit degrees, 4 bits,
                                                                       // Data,Var,Abs,Null
    0x65, 0x00, 0x81, 0x03,                                            //  4 bits Const,Var
    0xa4,                                                              //  Push
    0x09, 0x30, 0x09, 0x31, 0x16, 0x00, 0x80, 0x26, 0xff, 0x7f,        // X, Y -32768..32767
    0x36, 0x00, 0x80, 0x46, 0xff, 0x7f, 0x55, 0x0e, 0x75, 0x10, 0x95, 0x02, 0x81, 0x02,
    0xb4,  //  Pop
    0x05, 0x09, 0x19, 0x01, 0x29, 0x0c, 0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95, 0x0c, 0x81,
    0x02,                    //  Buttons 1..12
    0x95, 0x04, 0x81, 0x01,  //  padding to the byte
    0x85, 0x02,              //  Report ID 2
    0x19, 0x01, 0x29, 0x08, 0x15, 0x01, 0x25, 0x08, 0x75, 0x08, 0x95, 0x02, 0x81,
    0x00,                          //  array of 2 slots, Button 1..8
    0x0b, 0xcd, 0x00, 0x0c, 0x00,  //  Usage (Consumer / Play/Pause), extended
    0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x06,  // 1 bit, Rel
    0x95, 0x07, 0x81, 0x01,                                      // padding
    0xc0};

TEST(HidDescriptor, GamepadLayoutFieldByField) {
  const ReportDescriptor d = parseOk(kGamepad);
  EXPECT_TRUE(d.usesReportIds);
  ASSERT_EQ(d.collections.size(), 1u);
  EXPECT_EQ(d.collections[0].usage, makeUsage(1, 0x05));
  EXPECT_EQ(d.collections[0].type, 1);
  ASSERT_EQ(d.reports.size(), 2u);
  EXPECT_EQ(d.reports[0].id, 1);
  EXPECT_EQ(d.reports[0].bits, 4u + 4 + 32 + 12 + 4);
  EXPECT_EQ(d.reports[0].bytes(true), 8u);
  EXPECT_EQ(d.reports[1].id, 2);
  EXPECT_EQ(d.reports[1].bytes(true), 4u);
  ASSERT_EQ(d.fields.size(), 8u);

  const Field& hat = d.fields[0];
  EXPECT_EQ(hat.usages[0].min, makeUsage(1, 0x39));
  EXPECT_EQ(hat.bitOffset, 0u);
  EXPECT_EQ(hat.physicalMax, 315);
  EXPECT_EQ(hat.unit, 0x14u);
  EXPECT_TRUE(hat.flags & field_flag::kNullState);
  EXPECT_TRUE(d.fields[1].isPadding() && d.fields[1].isConstant());

  const Field& xy = d.fields[2];
  EXPECT_EQ(xy.bitOffset, 8u);
  EXPECT_EQ(xy.reportSize, 16u);
  EXPECT_EQ(xy.logicalMin, -32768);
  EXPECT_EQ(xy.logicalMax, 32767);
  EXPECT_EQ(xy.unitExponent, -2);  // nibble 0xE
  EXPECT_EQ(xy.elementUsage(0), makeUsage(1, 0x30));
  EXPECT_EQ(xy.elementUsage(1), makeUsage(1, 0x31));
  EXPECT_TRUE(xy.isSigned());

  // After Pop: the hat's globals are back (logical 0..7 until the buttons set 0..1, unit 0).
  const Field& buttons = d.fields[3];
  EXPECT_EQ(buttons.bitOffset, 40u);
  EXPECT_EQ(buttons.usageCount(), 12u);
  EXPECT_EQ(buttons.elementUsage(11), makeUsage(9, 12));
  EXPECT_EQ(buttons.unit, 0u);
  EXPECT_EQ(buttons.physicalMax, 315);  // physical range survives the Pop, as pushed

  const Field& slots = d.fields[5];
  EXPECT_EQ(slots.reportId, 2);
  EXPECT_FALSE(slots.isVariable());
  EXPECT_EQ(slots.bitOffset, 0u);
  const Field& play = d.fields[6];
  EXPECT_EQ(play.usages[0].min, makeUsage(0x0C, 0xCD));  // extended usage keeps its page
  EXPECT_TRUE(play.isRelative());
  EXPECT_EQ(play.bitOffset, 16u);
}

TEST(HidDescriptor, DecodesPackedValues) {
  const ReportDescriptor d = parseOk(kGamepad);
  // Report 1: hat 3, X = -2, Y = 1000, buttons 1 and 12.
  const uint16_t x = uint16_t(int16_t(-2)), y = 1000;
  const uint16_t buttons = (1u << 0) | (1u << 11);
  const Bytes r1 = {0x01,
                    0x03,
                    uint8_t(x),
                    uint8_t(x >> 8),
                    uint8_t(y),
                    uint8_t(y >> 8),
                    uint8_t(buttons),
                    uint8_t(buttons >> 8)};
  Expected<DecodedReport> r = decodeInputReport(d, r1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->reportId, 1);
  ASSERT_EQ(r->values.size(), 1u + 2 + 12);
  EXPECT_EQ(r->values[0].usage, makeUsage(1, 0x39));
  EXPECT_EQ(r->values[0].value, 3);
  EXPECT_EQ(r->values[1].value, -2);
  EXPECT_EQ(r->values[2].value, 1000);
  for (int b = 0; b < 12; ++b) {
    EXPECT_EQ(r->values[3 + b].usage, makeUsage(9, b + 1));
    EXPECT_EQ(r->values[3 + b].value, b == 0 || b == 11 ? 1 : 0) << b;
  }
  // Hat 15 is outside 0..7: its null state.
  Bytes nullHat = r1;
  nullHat[1] = 0x0F;
  EXPECT_FALSE(decodeInputReport(d, nullHat)->values[0].inRange);

  // Report 2: slots hold Button 3 and an empty slot (0 < logical minimum 1); Play/Pause bit.
  Expected<DecodedReport> r2 = decodeInputReport(d, Bytes{0x02, 0x03, 0x00, 0x01});
  ASSERT_TRUE(r2.ok()) << r2.error().message;
  ASSERT_EQ(r2->values.size(), 2u);
  EXPECT_EQ(r2->values[0].usage, makeUsage(9, 3));
  EXPECT_EQ(r2->values[1].usage, makeUsage(0x0C, 0xCD));
  EXPECT_EQ(r2->values[1].value, 1);
}

TEST(HidDescriptor, DecodeErrors) {
  const ReportDescriptor d = parseOk(kGamepad);
  EXPECT_NE(decodeInputReport(d, Bytes{0x01, 0x03}).error().message.find("is 2 bytes"),
            std::string::npos);
  EXPECT_NE(decodeInputReport(d, Bytes{0x07, 0, 0, 0}).error().message.find("report id 7"),
            std::string::npos);
  EXPECT_FALSE(decodeInputReport(d, Bytes{}).ok());
}

TEST(HidDescriptor, ExtractBitsAcrossBytes) {
  const Bytes b = {0xA5, 0x3C, 0xFF, 0x01, 0x80};
  EXPECT_EQ(extractBits(b, 0, 8), 0xA5u);
  EXPECT_EQ(extractBits(b, 4, 8), 0xCAu);
  EXPECT_EQ(extractBits(b, 0, 32), 0x01FF3CA5u);
  EXPECT_EQ(extractBits(b, 7, 32), (0x8001FF3CA5ull >> 7) & 0xFFFFFFFFu);
  EXPECT_EQ(extractBits(b, 39, 1), 1u);
  // Every (offset, size) against a bit-by-bit reference.
  std::mt19937 rng(7);
  Bytes r(12);
  for (uint8_t& v : r) v = uint8_t(rng());
  for (uint32_t off = 0; off < 64; ++off)
    for (uint32_t n = 1; n <= 32; ++n) {
      uint32_t want = 0;
      for (uint32_t i = 0; i < n; ++i)
        want |= uint32_t((r[(off + i) / 8] >> ((off + i) % 8)) & 1) << i;
      ASSERT_EQ(extractBits(r, off, n), want) << off << " " << n;
    }
}

TEST(HidDescriptor, ShuttleXpressRecordingFromTestData) {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_EQ(rec->vendor, 0x0b33);
  EXPECT_EQ(rec->product, 0x0020);
  const ReportDescriptor d = parseOk(rec->descriptor);
  ASSERT_EQ(d.reports.size(), 1u);
  EXPECT_EQ(d.reports[0].bytes(false), 5u);
  // Every event decodes; the first has the jog counter at 254, a later one button 5 down.
  for (const HidEvent& e : rec->events) ASSERT_TRUE(decodeInputReport(d, e.bytes).ok());
  const DecodedReport first = *decodeInputReport(d, rec->events[0].bytes);
  EXPECT_EQ(first.values[1].usage, makeUsage(1, 0x37));
  EXPECT_EQ(first.values[1].value, 254);
  const DecodedReport ring = *decodeInputReport(d, rec->events[7].bytes);
  EXPECT_EQ(ring.values[0].usage, makeUsage(1, 0x38));
  EXPECT_EQ(ring.values[0].value, 3);
  const DecodedReport press = *decodeInputReport(d, rec->events[9].bytes);
  EXPECT_EQ(press.values[2 + 4].usage, makeUsage(9, 5));
  EXPECT_EQ(press.values[2 + 4].value, 1);
}

TEST(HidDescriptor, SignedLogicalRangeAndOneByteMaximum) {
  // Logical Maximum 0xFF in one byte with minimum 0 means 255 (not -1); with minimum -1, -1.
  EXPECT_EQ(parseOk({0x09, 0x30, 0x15, 0x00, 0x25, 0xff, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02})
                .fields[0]
                .logicalMax,
            255);
  const ReportDescriptor neg =
      parseOk({0x09, 0x30, 0x15, 0x81, 0x25, 0x7f, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02});
  EXPECT_EQ(neg.fields[0].logicalMin, -127);
  EXPECT_EQ(*&decodeInputReport(neg, Bytes{0x81})->values[0].value, -127);
  EXPECT_EQ(*&decodeInputReport(neg, Bytes{0x7f})->values[0].value, 127);
}

TEST(HidDescriptor, LongItemsAreSkipped) {
  const ReportDescriptor d =
      parseOk({0xfe, 0x03, 0x10, 1, 2, 3, 0x09, 0x30, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02});
  EXPECT_EQ(d.longItems, 1u);
  EXPECT_EQ(d.fields.size(), 1u);
}

TEST(HidDescriptor, MalformedDescriptorsNameTheByte) {
  EXPECT_EQ(parseError({0x05, 0x01, 0x26, 0xff}),
            "byte 2: item 0x26 declares 2 data bytes, 1 remain");
  EXPECT_NE(
      parseError({0x76, 0xff, 0x01}).find("byte 0: Report Size 511 is over the HID limit of 256"),
      std::string::npos);
  EXPECT_NE(parseError({0x96, 0xff, 0xff}).find("Report Count 65535"), std::string::npos);
  EXPECT_NE(parseError({0xa1, 0x01, 0xa1, 0x00, 0xc0}).find("1 collection(s) left open"),
            std::string::npos);
  EXPECT_NE(parseError({0xc0}).find("byte 0: End Collection without an open collection"),
            std::string::npos);
  EXPECT_NE(parseError({0xb4}).find("Pop without a Push"), std::string::npos);
  EXPECT_NE(parseError({0x09, 0x30, 0x15, 0x05, 0x25, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02})
                .find("byte 10: Logical Minimum 5 is above Logical Maximum 1"),
            std::string::npos);
  EXPECT_NE(parseError({0x85, 0x00}).find("Report ID 0 is outside 1..255"), std::string::npos);
  EXPECT_NE(parseError({0x19, 0x09, 0x29, 0x02}).find("above Usage Maximum"), std::string::npos);
  EXPECT_NE(
      parseError({0x19, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02}).find("Usage Minimum without"),
      std::string::npos);
  EXPECT_NE(parseError({0xfe, 0x09, 0x00, 0x01}).find("long item declares 9"), std::string::npos);
  EXPECT_NE(parseError({0x0c}).find("reserved type"), std::string::npos);
  EXPECT_NE(parseError({0x1a, 0x01, 0x00, 0x2a, 0xff, 0xff}).find("makes more than 12288"),
            std::string::npos);
  // 256 bits x 12288 elements is far over 16384 bytes.
  EXPECT_NE(parseError({0x76, 0x00, 0x01, 0x96, 0x00, 0x30, 0x81, 0x02})
                .find("over the HID limit of 16384"),
            std::string::npos);
  Bytes deep;
  for (int i = 0; i < 65; ++i) deep.insert(deep.end(), {0xa1, 0x00});
  EXPECT_NE(parseError(deep).find("nested deeper than 64"), std::string::npos);
  Bytes pushes(17, 0xa4);
  EXPECT_NE(parseError(pushes).find("Push nested deeper than 16"), std::string::npos);
  EXPECT_NE(parseError(Bytes(4097, 0x00)).find("over the limit of 4096"), std::string::npos);
  // Fields without a report id in a descriptor that uses them.
  EXPECT_NE(parseError({0x75, 0x08, 0x95, 0x01, 0x81, 0x01, 0x85, 0x01})
                .find("byte 6: Report ID after fields that had none"),
            std::string::npos);
}

TEST(HidDescriptor, EveryTruncationOfARealDescriptorIsAnErrorOrAPrefix) {
  // Cutting the gamepad descriptor anywhere never crashes; every cut inside an item or inside
  // the collection (which opens at byte 4) is an error.
  for (size_t n = 0; n < kGamepad.size(); ++n) {
    const Bytes cut(kGamepad.begin(), kGamepad.begin() + n);
    Expected<ReportDescriptor> d = parseReportDescriptor(cut);
    EXPECT_EQ(d.ok(), n == 0 || n == 2 || n == 4) << n;
  }
}

TEST(HidDescriptor, RandomBytesNeverCrash) {
  std::mt19937 rng(42);
  size_t ok = 0;
  for (int i = 0; i < 20000; ++i) {
    Bytes b(rng() % 64);
    for (uint8_t& v : b) v = uint8_t(rng());
    Expected<ReportDescriptor> d = parseReportDescriptor(b);
    if (!d) continue;
    ++ok;
    for (const Report& r : d->reports) {
      if (r.kind != ReportKind::Input) continue;
      Bytes report(r.bytes(d->usesReportIds));
      for (uint8_t& v : report) v = uint8_t(rng());
      if (d->usesReportIds) report[0] = r.id;
      EXPECT_TRUE(decodeInputReport(*d, report).ok());
    }
  }
  EXPECT_GT(ok, 0u);
}

TEST(HidDescriptor, Names) {
  EXPECT_EQ(usageName(makeUsage(1, 0x37)), "Generic Desktop / Dial");
  EXPECT_EQ(usageName(makeUsage(9, 4)), "Button / Button 4");
  EXPECT_EQ(usageName(makeUsage(0xFF00, 1)), "Vendor 0xFF00 / 0x0001");
  EXPECT_EQ(flagsToString(field_flag::kVariable | field_flag::kRelative), "Data,Var,Rel");
  EXPECT_EQ(flagsToString(field_flag::kConstant), "Const,Arr,Abs");
}

}  // namespace
}  // namespace mimic::hid
