// Mapping profiles and the Mapper (mapping.h): parsing with JSON-path errors, identity
// matching, gains, acceleration, ranges, invert, dead zones, rate bindings, soft takeover,
// banks and commands; the shipped profiles in data/devices load and bind to the shuttles.
#include <gtest/gtest.h>

#include <cmath>

#include "mimic/hid/mapping.h"
#include "mimic/hid/recording.h"

namespace mimic::hid {
namespace {

std::string profileJson(const std::string& bindings, const std::string& extra = "") {
  return R"({"format": "mimic-hid-profile", "version": 1, "name": "t",
             "match": {"vendor": "0x0b33", "product": 32}, "bindings": [)" +
         bindings + "]" + extra + "}";
}

Profile parseOk(const std::string& text) {
  Expected<Profile> p = parseProfile(text, "t.json");
  EXPECT_TRUE(p.ok()) << (p ? "" : p.error().message);
  return p ? *p : Profile{};
}

std::vector<Control> controls() {
  std::vector<Control> c(4);
  c[0].name = "Dial";
  c[0].kind = ControlKind::Relative;
  c[1].name = "Ring";
  c[1].kind = ControlKind::Absolute;
  c[1].centred = true;
  c[2].name = "Fader";
  c[2].kind = ControlKind::Absolute;
  c[3].name = "Button 1";
  c[3].kind = ControlKind::Button;
  return c;
}

ControlEvent ev(size_t control, double value) {
  return {control, controls()[control].kind, value, 0, 0};
}

Mapper mapperFor(const std::string& bindings, const std::string& extra = "") {
  Expected<Mapper> m = Mapper::create(parseOk(profileJson(bindings, extra)), controls());
  EXPECT_TRUE(m.ok()) << (m ? "" : m.error().message);
  return std::move(m).value();
}

double changeOf(const MapperOutput& o, const std::string& target) {
  for (auto it = o.changes.rbegin(); it != o.changes.rend(); ++it)
    if (it->target == target) return it->value;
  return NAN;
}

TEST(HidProfile, ParsesAndMatchesByIdentity) {
  const Profile p = parseOk(profileJson(R"({"control": "Dial", "target": "age"})"));
  EXPECT_EQ(*p.match.vendor, 0x0b33);
  EXPECT_EQ(*p.match.product, 0x0020);
  ASSERT_EQ(p.bindings.size(), 1u);
  EXPECT_DOUBLE_EQ(p.bindings[0].rangeMax, 100.0);  // age's default range
  DeviceIdentity id{0x0b33, 0x0020, "SN1", 0, 0x0c, 1};
  EXPECT_TRUE(p.match.matches(id));
  id.product = 0x0030;
  EXPECT_FALSE(p.match.matches(id));
  const Profile generic = parseOk(
      R"({"format": "mimic-hid-profile", "version": 1, "match": {"usage_page": 1, "usage": 5},
          "bindings": []})");
  EXPECT_TRUE(generic.match.matches({0x1234, 0x5678, "", -1, 1, 5}));
  EXPECT_FALSE(generic.match.matches({0x1234, 0x5678, "", -1, 1, 4}));
  // The specific profile wins over the generic one, whichever is listed first.
  ProfileSet set;
  set.profiles = {p, generic};
  Profile serial = p;
  serial.match.serial = "SN1";
  serial.name = "serial";
  set.profiles.push_back(serial);
  EXPECT_EQ(set.bestFor({0x0b33, 0x0020, "SN1", 0, 1, 5})->name, "serial");
  EXPECT_EQ(set.bestFor({0x0b33, 0x0020, "SN2", 0, 1, 5})->name, "t");
  EXPECT_EQ(set.bestFor({0x0001, 0x0002, "", 0, 1, 5}), &set.profiles[1]);
  EXPECT_EQ(set.bestFor({0x0001, 0x0002, "", 0, 1, 6}), nullptr);
}

TEST(HidProfile, ErrorsNameFileAndJsonPath) {
  auto err = [](const std::string& text) {
    Expected<Profile> p = parseProfile(text, "t.json");
    EXPECT_FALSE(p.ok());
    return p ? "" : p.error().message;
  };
  EXPECT_NE(err(profileJson(R"({"control": "Dial", "target": "age", "gain": "x"})"))
                .find("t.json: /bindings/0/gain: must be a number"),
            std::string::npos);
  EXPECT_NE(err(profileJson(R"({"control": "Dial", "target": "nose"})"))
                .find("t.json: /bindings/0/target: 'nose' is not a target"),
            std::string::npos);
  EXPECT_NE(err(profileJson(R"({"control": "Dial", "target": "command:fly"})"))
                .find("/bindings/0/target"),
            std::string::npos);
  EXPECT_NE(err(profileJson(R"({"control": "Dial", "target": "age", "range": [5, 1]})"))
                .find("/bindings/0/range: must be [low, high]"),
            std::string::npos);
  EXPECT_NE(err(profileJson(R"({"control": "Dial", "target": "age", "mode": "wild"})"))
                .find("/bindings/0/mode"),
            std::string::npos);
  EXPECT_NE(err(profileJson("{}", R"(, "banks": [{"bindings": [{"control": "Dial"}]}])"))
                .find("/banks/0/bindings/0/target"),
            std::string::npos);
  EXPECT_NE(err(R"({"format": "mimic-hid-profile", "version": 1, "match": {"vendor": "0xzz"},
                    "bindings": []})")
                .find("/match/vendor: must be an integer"),
            std::string::npos);
  EXPECT_NE(err(R"({"format": "mimic-scene", "version": 1})").find("t.json"), std::string::npos);
  EXPECT_NE(err("{\"format\": ").find("t.json"), std::string::npos);
  // Against the device's controls: an unknown control and absolute mode on an encoder.
  Expected<Mapper> m = Mapper::create(parseOk(profileJson(R"({"control": "Knob", "target": "age"},
                             {"control": "Dial", "target": "age", "mode": "absolute"},
                             {"control": "Knob", "target": "age", "optional": true})")),
                                      controls());
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("t.json: /bindings/0/control: the device has no control 'Knob'"),
            std::string::npos)
      << m.error().message;
  EXPECT_NE(m.error().message.find("t.json: /bindings/1/mode: 'Dial' is a relative encoder"),
            std::string::npos);
  EXPECT_EQ(m.error().message.find("/bindings/2"), std::string::npos);  // optional: skipped
}

TEST(HidMapper, RelativeGainAccelerationRangeInvert) {
  Mapper m = mapperFor(
      R"({"control": "Dial", "target": "action:a", "gain": 0.1, "acceleration": 2, "range": [0, 1]},
         {"control": "Dial", "target": "action:b", "gain": 0.1, "invert": true, "range": [-1, 1]})");
  m.setValue("action:a", 0.2);
  m.setValue("action:b", 0.0);
  MapperOutput o = m.update({ev(0, 2.0)}, 1 / 24.0);
  EXPECT_NEAR(changeOf(o, "action:a"), 0.2 + 0.1 * 4.0, 1e-12);  // 2 detents, squared
  EXPECT_NEAR(changeOf(o, "action:b"), -0.2, 1e-12);
  o = m.update({ev(0, 3.0)}, 1 / 24.0);
  EXPECT_DOUBLE_EQ(changeOf(o, "action:a"), 1.0);  // clamped to the range
  o = m.update({ev(0, -1.0)}, 1 / 24.0);
  EXPECT_NEAR(changeOf(o, "action:a"), 0.9, 1e-12);  // sign kept through the curve
}

TEST(HidMapper, AbsoluteDeadZoneAndSoftTakeover) {
  Mapper m = mapperFor(
      R"({"control": "Fader", "target": "age", "mode": "absolute", "range": [20, 80]},
         {"control": "Ring", "target": "action:a", "mode": "absolute", "range": [-1, 1],
          "dead_zone": 0.2, "soft_takeover": false})");
  // Ring: centred; within the dead zone is the rest value, beyond it rescaled to the end.
  EXPECT_DOUBLE_EQ(changeOf(m.update({ev(1, 0.55)}, 0), "action:a"), 0.0);
  EXPECT_NEAR(changeOf(m.update({ev(1, 0.8)}, 0), "action:a"), (0.6 - 0.2) / 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(changeOf(m.update({ev(1, 0.0)}, 0), "action:a"), -1.0);
  // Fader with soft takeover: age is 50; the fader at 0.1 (age 26) does nothing, nor at 0.3
  // (38); crossing 50 (0.6 -> 56) takes over, and from then on it follows.
  m.setValue("age", 50.0);
  EXPECT_TRUE(m.update({ev(2, 0.1)}, 0).changes.empty());
  EXPECT_TRUE(m.update({ev(2, 0.3)}, 0).changes.empty());
  EXPECT_DOUBLE_EQ(changeOf(m.update({ev(2, 0.6)}, 0), "age"), 56.0);
  EXPECT_DOUBLE_EQ(changeOf(m.update({ev(2, 0.2)}, 0), "age"), 32.0);
  // A UI edit moves age away: the fader must catch it again.
  m.setValue("age", 70.0);
  EXPECT_TRUE(m.update({ev(2, 0.25)}, 0).changes.empty());
  EXPECT_DOUBLE_EQ(changeOf(m.update({ev(2, 0.833)}, 0), "age"), 20 + 60 * 0.833);
}

TEST(HidMapper, RateBindingIntegratesDeflectionOverTime) {
  Mapper m =
      mapperFor(R"({"control": "Ring", "target": "playhead", "gain": 48, "dead_zone": 0.1})");
  m.setValue("playhead", 10.0);
  // Ring at +full: 48 frames a second; half a second of frames moves the playhead by 24.
  MapperOutput o = m.update({ev(1, 1.0)}, 0.25);
  EXPECT_DOUBLE_EQ(changeOf(o, "playhead"), 22.0);
  o = m.update({}, 0.25);  // still deflected: still moving
  EXPECT_DOUBLE_EQ(changeOf(o, "playhead"), 34.0);
  o = m.update({ev(1, 0.5)}, 0.25);  // released to the centre: stops
  EXPECT_TRUE(o.changes.empty());
}

TEST(HidMapper, BanksAndCommands) {
  Mapper m = mapperFor(R"({"control": "Button 1", "target": "command:next_bank"},
                          {"control": "Fader", "target": "command:record"})",
                       R"(, "banks": [
      {"name": "a", "bindings": [{"control": "Dial", "target": "action:a", "gain": 0.5}]},
      {"name": "b", "bindings": [{"control": "Dial", "target": "action:b", "gain": 0.5},
                                 {"control": "Ring", "target": "command:play_pause"}]}])");
  EXPECT_EQ(m.bankCount(), 2u);
  MapperOutput o = m.update({ev(0, 1.0)}, 0);
  EXPECT_DOUBLE_EQ(changeOf(o, "action:a"), 0.5);
  EXPECT_TRUE(std::isnan(changeOf(o, "action:b")));
  o = m.update({ev(3, 1.0), ev(0, 1.0)}, 0);  // bank switch applies to the rest of the frame
  EXPECT_EQ(m.bank(), 1u);
  EXPECT_DOUBLE_EQ(changeOf(o, "action:b"), 0.5);
  o = m.update({ev(3, 0.0), ev(1, 0.9), ev(2, 0.3)}, 0);  // a release fires nothing
  EXPECT_EQ(o.commands, (std::vector<std::string>{"play_pause", "record"}));
  (void)m.update({ev(3, 1.0)}, 0);
  EXPECT_EQ(m.bank(), 0u);  // wraps around
}

TEST(HidProfile, ShippedProfilesLoadAndBindToTheirDevices) {
  ProfileSet set = loadProfiles({MIMIC_SOURCE_DIR "/data/devices"});
  EXPECT_TRUE(set.problems.empty()) << set.problems[0];
  ASSERT_GE(set.profiles.size(), 4u);
  for (const char* name : {"shuttlexpress", "shuttlepro_v2"}) {
    Expected<HidRecording> rec =
        loadHidRecording(std::string(MIMIC_TEST_DATA_DIR "/hid/") + name + ".hid");
    ASSERT_TRUE(rec.ok());
    const Profile* p = set.bestFor({rec->vendor, rec->product, "", 0, 0x0c, 1});
    ASSERT_NE(p, nullptr) << name;
    EXPECT_NE(p->name.find("Contour"), std::string::npos);
    ControlDecoder d =
        ControlDecoder::create(*parseReportDescriptor(rec->descriptor), rec->vendor, rec->product);
    Expected<Mapper> m = Mapper::create(*p, d.controls());
    EXPECT_TRUE(m.ok()) << (m ? "" : m.error().message);
  }
  // The generic gamepad profile binds to a gamepad whatever its vendor.
  const Profile* pad = set.bestFor({0x045e, 0x028e, "", 0, 1, 5});
  ASSERT_NE(pad, nullptr);
  EXPECT_EQ(pad->name, "Generic gamepad");
  std::vector<Control> c(2);
  c[0].name = "X";
  c[0].kind = ControlKind::Absolute;
  c[0].centred = true;
  c[1].name = "Button 1";
  EXPECT_TRUE(Mapper::create(*pad, c).ok());
}

}  // namespace
}  // namespace mimic::hid
