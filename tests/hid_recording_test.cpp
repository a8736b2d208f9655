// hid-recorder text files (recording.h): reading the hid-tools format, writing it back, and
// errors that name the line.
#include <gtest/gtest.h>

#include "mimic/hid/recording.h"

namespace mimic::hid {
namespace {

std::string errorOf(const std::string& text) {
  Expected<HidRecording> r = parseHidRecording(text, "t.hid");
  EXPECT_FALSE(r.ok());
  return r ? "" : r.error().message;
}

TEST(HidRecording, ReadsTheHidToolsFormat) {
  const std::string text =
      "# hid-recorder output\n"
      "D: 0\n"
      "R: 4 05 01 09 30\n"
      "N: Knob   Box 2\n"
      "P: usb-0000:00:14.0-2/input0\n"
      "I: 3 0b33 0020\r\n"
      "# a comment between events\n"
      "E: 000000.000000 2 01 ff\n"
      "E: 000012.345678 3 01 02 0a\n";
  Expected<HidRecording> r = parseHidRecording(text, "t.hid");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->name, "Knob   Box 2");
  EXPECT_EQ(r->phys, "usb-0000:00:14.0-2/input0");
  EXPECT_EQ(r->bus, 3u);
  EXPECT_EQ(r->vendor, 0x0b33);
  EXPECT_EQ(r->product, 0x0020);
  EXPECT_EQ(r->descriptor, (std::vector<uint8_t>{0x05, 0x01, 0x09, 0x30}));
  ASSERT_EQ(r->events.size(), 2u);
  EXPECT_EQ(r->events[1].microseconds, 12345678u);
  EXPECT_EQ(r->events[1].bytes, (std::vector<uint8_t>{1, 2, 10}));
}

TEST(HidRecording, RoundTrip) {
  HidRecording rec;
  rec.name = "Contour Design ShuttlePRO v2";
  rec.bus = 3;
  rec.vendor = 0x0b33;
  rec.product = 0x0030;
  rec.phys = "usb-1/input0";
  rec.descriptor = {0xa1, 0x01, 0xc0};
  rec.events = {{0, {0, 1}}, {999999, {2}}, {1000000, {}}, {3600000001ull, {0xff, 0x00}}};
  const std::string text = serializeHidRecording(rec, {"recorded by mimic hid record"});
  EXPECT_NE(text.find("E: 003600.000001 2 ff 00\n"), std::string::npos) << text;
  EXPECT_NE(text.find("I: 3 0b33 0030\n"), std::string::npos);
  Expected<HidRecording> back = parseHidRecording(text, "t.hid");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, rec);
}

TEST(HidRecording, OtherDevicesOfAMultiDeviceRecordingAreSkipped) {
  Expected<HidRecording> r = parseHidRecording(
      "D: 0\nR: 1 c0\nE: 000000.000000 1 01\nD: 1\nR: 2 a1 01\nE: 000000.000001 1 02\n", "t");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->descriptor.size(), 1u);
  EXPECT_EQ(r->events.size(), 1u);
}

TEST(HidRecording, ErrorsNameTheLine) {
  EXPECT_EQ(errorOf("R: 2 05\n"), "t.hid:1: R: declares 2 bytes, 1 given");
  EXPECT_EQ(errorOf("R: 1 c0\nE: 000000.000000 2 01\n"), "t.hid:2: E: declares 2 bytes, 1 given");
  EXPECT_EQ(errorOf("E: 000000.000000 1 01\n"), "t.hid:1: E: line before the R: descriptor line");
  EXPECT_EQ(errorOf("R: 1 zz\n"), "t.hid:1: R: 'zz' is not a hex byte");
  EXPECT_EQ(errorOf("R: 1 100\n"), "t.hid:1: R: '100' is not a hex byte");
  EXPECT_EQ(errorOf("R: 9999 00\n"), "t.hid:1: R: byte count 9999 is over the limit of 4096");
  EXPECT_NE(errorOf("R: 1 c0\nE: 12.5 1 00\n").find("t.hid:2: E: needs a timestamp"),
            std::string::npos);
  EXPECT_EQ(errorOf("R: 1 c0\nE: 000001.000000 1 00\nE: 000000.500000 1 00\n"),
            "t.hid:3: E: timestamp goes back in time");
  EXPECT_EQ(errorOf("R: 1 c0\nR: 1 c0\n"), "t.hid:2: a second R: line (one device per file)");
  EXPECT_NE(errorOf("I: 3 10000 1\nR: 1 c0\n").find("t.hid:1: I: needs"), std::string::npos);
  EXPECT_NE(errorOf("hello world\n").find("t.hid:1: unknown line kind 'hello'"), std::string::npos);
  EXPECT_EQ(errorOf("N: nothing else\n"), "t.hid: no R: descriptor line");
  EXPECT_EQ(errorOf(""), "t.hid: no R: descriptor line");
}

TEST(HidRecording, MissingFileNamesThePath) {
  Expected<HidRecording> r = loadHidRecording("/nonexistent/knob.hid");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/knob.hid"), std::string::npos);
}

}  // namespace
}  // namespace mimic::hid
