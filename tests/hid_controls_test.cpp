// Control normalisation (controls.h): buttons, absolute axes, relative encoders, wrapping
// counters turned into deltas, quirks, resolution multipliers and per-frame coalescing.
#include <gtest/gtest.h>

#include "mimic/hid/controls.h"
#include "mimic/hid/recording.h"

namespace mimic::hid {
namespace {

using Bytes = std::vector<uint8_t>;

ControlDecoder shuttle(uint16_t product = 0x0020) {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  EXPECT_TRUE(rec.ok());
  return ControlDecoder::create(*parseReportDescriptor(rec->descriptor), 0x0b33, product);
}

std::vector<ControlEvent> feed(ControlDecoder& d, const Bytes& b) {
  std::vector<ControlEvent> out;
  EXPECT_TRUE(d.feed(b, 0, &out).ok());
  return out;
}

TEST(HidControls, ShuttleQuirksMakeTheJogAnEncoderAndTheRingAnAxis) {
  ControlDecoder d = shuttle();
  const int wheel = d.find("Wheel"), dial = d.find("Dial"), b5 = d.find("Button 5");
  ASSERT_GE(wheel, 0);
  ASSERT_GE(dial, 0);
  ASSERT_GE(b5, 0);
  EXPECT_EQ(d.controls()[wheel].kind, ControlKind::Absolute);
  EXPECT_TRUE(d.controls()[wheel].centred);
  EXPECT_EQ(d.controls()[dial].kind, ControlKind::Relative);
  EXPECT_TRUE(d.controls()[dial].counter);
  EXPECT_NE(d.controls()[dial].quirk, nullptr);
  EXPECT_EQ(d.controls()[b5].kind, ControlKind::Button);

  // The first report sets the counter's reference: the ring at rest is reported (0.5).
  auto e = feed(d, {0x00, 0xfe, 0, 0, 0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].control, size_t(wheel));
  EXPECT_DOUBLE_EQ(e[0].value, 0.5);
  // fe -> ff -> 00 -> 01: +1 each, across the wrap; 01 -> fe: -3 the short way round.
  for (uint8_t v : {0xff, 0x00, 0x01}) {
    e = feed(d, {0x00, v, 0, 0, 0});
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].control, size_t(dial));
    EXPECT_DOUBLE_EQ(e[0].value, 1.0);
  }
  e = feed(d, {0x00, 0xfe, 0, 0, 0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].value, -3.0);
  // Nothing changed: no events.
  EXPECT_TRUE(feed(d, {0x00, 0xfe, 0, 0, 0}).empty());
  // Ring to -7: its end stop, 0.0; button 5 (bit 4 of byte 3) down then up.
  e = feed(d, {0xf9, 0xfe, 0, 0x10, 0});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].value, 0.0);
  EXPECT_EQ(e[1].control, size_t(b5));
  EXPECT_DOUBLE_EQ(e[1].value, 1.0);
  e = feed(d, {0xf9, 0xfe, 0, 0x00, 0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].value, 0.0);
}

TEST(HidControls, WithoutTheQuirkTheDescriptorIsTakenAtItsWord) {
  ControlDecoder d = shuttle(0x9999);  // not a Contour product id: no quirk applies
  const Control& dial = d.controls()[d.find("Dial")];
  EXPECT_EQ(dial.kind, ControlKind::Relative);
  EXPECT_FALSE(dial.counter);
  EXPECT_EQ(d.controls()[d.find("Wheel")].kind, ControlKind::Relative);
  // A relative field's value is its delta: 254 read as is (0..255 unsigned).
  auto e = feed(d, {0x00, 0xfe, 0, 0, 0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].value, 254.0);
}

TEST(HidControls, WrapFlagCounterAndResolutionMultiplier) {
  // Application collection: an absolute Dial 0..99 with Wrap, a relative Wheel -127..127 and
  // a Resolution Multiplier feature (physical 1..8) in the same collection.
  const Bytes desc = {0x05, 0x01, 0x09, 0x08, 0xa1, 0x01,  //
                      0x09, 0x37, 0x15, 0x00, 0x25, 0x63, 0x75, 0x08, 0x95, 0x01,
                      0x81, 0x0a, 0x09, 0x38, 0x15, 0x81, 0x25, 0x7f, 0x81, 0x06,  //
                      0x09, 0x48, 0x15, 0x00, 0x25, 0x01, 0x35, 0x01, 0x45, 0x08,
                      0x75, 0x02, 0xb1, 0x02, 0x75, 0x06, 0xb1, 0x01, 0xc0};
  Expected<ReportDescriptor> rd = parseReportDescriptor(desc);
  ASSERT_TRUE(rd.ok()) << rd.error().message;
  ControlDecoder d = ControlDecoder::create(*rd, 0x1234, 0x5678);
  const Control& dial = d.controls()[d.find("Dial")];
  const Control& wheel = d.controls()[d.find("Wheel")];
  EXPECT_TRUE(dial.counter);
  EXPECT_EQ(wheel.kind, ControlKind::Relative);
  EXPECT_DOUBLE_EQ(wheel.multiplier, 8.0);
  EXPECT_DOUBLE_EQ(dial.multiplier, 8.0);
  (void)feed(d, {98, 0});
  auto e = feed(d, {1, 4});  // 98 -> 1 over the wrap of 100: +3 raw; wheel +4 raw
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].value, 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(e[1].value, 0.5);
  e = feed(d, {1, uint8_t(int8_t(-8))});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].value, -1.0);
}

TEST(HidControls, ArrayButtonsPressAndRelease) {
  // Two array slots over Button 1..4 (logical 1..4; 0 is an empty slot).
  const Bytes desc = {0x05, 0x09, 0x19, 0x01, 0x29, 0x04, 0x15, 0x01,
                      0x25, 0x04, 0x75, 0x08, 0x95, 0x02, 0x81, 0x00};
  ControlDecoder d = ControlDecoder::create(*parseReportDescriptor(desc), 1, 2);
  ASSERT_EQ(d.controls().size(), 4u);
  auto e = feed(d, {2, 0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(d.controls()[e[0].control].name, "Button 2");
  EXPECT_DOUBLE_EQ(e[0].value, 1.0);
  e = feed(d, {4, 2});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(d.controls()[e[0].control].name, "Button 4");
  e = feed(d, {0, 0});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].value, 0.0);
  EXPECT_DOUBLE_EQ(e[1].value, 0.0);
}

TEST(HidControls, DuplicateUsagesGetNumberedNames) {
  const Bytes desc = {0x05, 0x01, 0x09, 0x37, 0x09, 0x37, 0x15, 0x00, 0x26,
                      0xff, 0x00, 0x75, 0x08, 0x95, 0x02, 0x81, 0x02};
  ControlDecoder d = ControlDecoder::create(*parseReportDescriptor(desc), 1, 2);
  ASSERT_EQ(d.controls().size(), 2u);
  EXPECT_EQ(d.controls()[0].name, "Dial");
  EXPECT_EQ(d.controls()[1].name, "Dial #2");
  EXPECT_EQ(d.controls()[1].kind, ControlKind::Absolute);
}

TEST(HidControls, BadReportChangesNothing) {
  ControlDecoder d = shuttle();
  std::vector<ControlEvent> out;
  EXPECT_FALSE(d.feed(Bytes{0x00, 0x10}, 0, &out).ok());
  EXPECT_TRUE(out.empty());
}

TEST(HidControls, CoalesceSumsDeltasKeepsLastAxisAndEveryButtonEdge) {
  std::vector<ControlEvent> e = {
      {0, ControlKind::Relative, 1.0, 0, 1}, {1, ControlKind::Absolute, 0.2, 0, 2},
      {2, ControlKind::Button, 1.0, 1, 3},   {0, ControlKind::Relative, 2.0, 0, 4},
      {2, ControlKind::Button, 0.0, 0, 5},   {1, ControlKind::Absolute, 0.7, 0, 6},
      {0, ControlKind::Relative, -0.5, 0, 7}};
  coalesce(e);
  ASSERT_EQ(e.size(), 4u);
  EXPECT_EQ(e[0].control, 0u);
  EXPECT_DOUBLE_EQ(e[0].value, 2.5);
  EXPECT_EQ(e[0].microseconds, 7u);
  EXPECT_DOUBLE_EQ(e[1].value, 0.7);
  EXPECT_DOUBLE_EQ(e[2].value, 1.0);
  EXPECT_DOUBLE_EQ(e[3].value, 0.0);
}

}  // namespace
}  // namespace mimic::hid
