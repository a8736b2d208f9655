// LiveInput (live_input.h), the virtual dial box and its report encoder (virtual_device.h), and
// keymaps (keymap.h): reports in, edits out, with no window and no device. Bound controls move
// their targets by the profile's gain; learn mode binds the moved control (and not a jittering
// one), saves it and uses it; a take records reduced keys that revert bit for bit; a device that
// goes away is forgotten cleanly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "mimic/anim/curve.h"
#include "mimic/hid/keymap.h"
#include "mimic/hid/live_input.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/virtual_device.h"
#include "mimic/util/atomic_file.h"

namespace mimic::hid {
namespace {

std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("hid_live_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A document of plain numbers: what the mappers start from.
struct FakeDocument {
  std::map<std::string, double> values;
  int frame = 1;
  bool playing = false;
  LiveState state() {
    LiveState s;
    s.value = [this](const std::string& t) -> std::optional<double> {
      auto it = values.find(t);
      if (it != values.end()) return it->second;
      if (t == "age") return 30.0;
      if (t.rfind("emphasis:", 0) == 0) return 1.0;
      if (t.rfind("action:", 0) == 0) return 0.0;
      return std::nullopt;
    };
    s.frame = frame;
    s.frameStart = 1;
    s.frameEnd = 120;
    s.time = (frame - 1) / 24.0;
    s.playing = playing;
    return s;
  }
  // Applies a frame's changes as the viewer does.
  void apply(const LiveFrame& f) {
    for (const ParameterChange& c : f.changes) {
      if (c.target == "playhead")
        frame = int(std::lround(c.value));
      else
        values[c.target] = c.value;
    }
  }
};

double changeOf(const LiveFrame& f, const std::string& target) {
  for (const ParameterChange& c : f.changes)
    if (c.target == target) return c.value;
  ADD_FAILURE() << "no change of " << target;
  return NAN;
}

LiveInputOptions options(const std::filesystem::path& user) {
  LiveInputOptions o;
  o.profileFolders = {std::filesystem::path(MIMIC_SOURCE_DIR) / "data/devices", user};
  o.userFolder = user;
  return o;
}

LiveInput withVirtualBox(const std::filesystem::path& user) {
  Expected<LiveInput> in = LiveInput::create(options(user));
  EXPECT_TRUE(in.ok());
  Expected<Profile> builtIn = VirtualDialBox::builtInProfile();
  EXPECT_TRUE(builtIn.ok()) << (builtIn ? "" : builtIn.error().message);
  EXPECT_TRUE(in->attach(VirtualDialBox::key(), VirtualDialBox::name(),
                         VirtualDialBox::descriptorBytes(), VirtualDialBox::identity(), &*builtIn)
                  .ok());
  return std::move(*in);
}

void feed(LiveInput& in, VirtualDialBox& box) {
  for (const auto& r : box.takeReports()) in.report(VirtualDialBox::key(), r, 0);
}

TEST(HidVirtualDialBox, DescriptorNamesItsControlsAndReportsSplitLongTurns) {
  Expected<ReportDescriptor> d = parseReportDescriptor(VirtualDialBox::descriptorBytes());
  ASSERT_TRUE(d.ok()) << d.error().message;
  const ControlDecoder dec = ControlDecoder::create(*d, 0, 0x6d69);
  ASSERT_EQ(dec.controls().size(), size_t(kVirtualKnobs + kVirtualFaders + kVirtualButtons));
  EXPECT_EQ(dec.controls()[0].name, "Dial");
  EXPECT_EQ(dec.controls()[7].name, "Dial #8");
  EXPECT_EQ(dec.controls()[7].kind, ControlKind::Relative);
  EXPECT_EQ(dec.controls()[8].name, "Slider");
  EXPECT_EQ(dec.controls()[8].kind, ControlKind::Absolute);
  EXPECT_FALSE(dec.controls()[8].centred);
  EXPECT_EQ(dec.controls()[19].name, "Button 8");
  EXPECT_EQ(dec.controls()[19].kind, ControlKind::Button);

  // 300 detents do not fit one signed byte: three reports that add up exactly.
  VirtualDialBox box;
  box.turn(2, 300);
  box.turn(2, 5);
  const auto reports = box.takeReports();
  ASSERT_EQ(reports.size(), 3u);
  ControlDecoder decoder = ControlDecoder::create(*d, 0, 0x6d69);
  std::vector<ControlEvent> events;
  for (const auto& r : reports) ASSERT_TRUE(decoder.feed(r, 0, &events).ok());
  double sum = 0.0;
  for (const ControlEvent& e : events)
    if (e.control == 2) sum += e.value;
  EXPECT_EQ(sum, 305.0);
  // A click is a press and a release, both kept.
  box.click(4);
  const auto click = box.takeReports();
  ASSERT_EQ(click.size(), 2u);
  EXPECT_EQ(click[0].back(), 1u << 4);
  EXPECT_EQ(click[1].back(), 0u);
}

TEST(HidVirtualDialBox, EncoderRoundTripsThroughTheDecoderAndRefusesBadValues) {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlepro_v2.hid");
  ASSERT_TRUE(rec.ok());
  Expected<ReportDescriptor> d = parseReportDescriptor(rec->descriptor);
  ASSERT_TRUE(d.ok());
  Expected<std::vector<uint8_t>> report = blankInputReport(*d, 0);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->size(), 5u);
  // Every variable field element written is read back by the independent decoder.
  for (size_t f = 0; f < d->fields.size(); ++f) {
    const Field& field = d->fields[f];
    if (field.kind != ReportKind::Input || !field.isVariable() || field.isConstant()) continue;
    for (uint32_t e = 0; e < field.reportCount; ++e) {
      const int32_t v = e % 2 ? field.logicalMax : field.logicalMin + (field.logicalMax > 0);
      ASSERT_TRUE(setFieldValue(*d, f, e, v, *report).ok());
      Expected<DecodedReport> back = decodeInputReport(*d, *report);
      ASSERT_TRUE(back.ok());
      bool found = false;
      for (const FieldValue& fv : back->values)
        if (fv.field == f && fv.element == e) {
          EXPECT_EQ(fv.value, v) << "field " << f << " element " << e;
          found = true;
        }
      EXPECT_TRUE(found);
    }
  }
  const Status bad = setFieldValue(*d, 0, 0, 99, *report);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("outside the field's logical range"), std::string::npos);
  EXPECT_FALSE(setFieldValue(*d, 0, 7, 0, *report).ok());
  EXPECT_FALSE(blankInputReport(*d, 9).ok());
}

TEST(HidLiveInput, ShuttleJogMovesItsBankTargetsByTheProfilesGain) {
  const auto user = tempDir("jog");
  Expected<LiveInput> in = LiveInput::create(options(user));
  ASSERT_TRUE(in.ok());
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  DeviceIdentity id;
  id.vendor = rec->vendor;
  id.product = rec->product;
  ASSERT_TRUE(in->attach("xpress", "ShuttleXpress", rec->descriptor, id).ok());
  ASSERT_EQ(in->devices()[0].profile, "Contour ShuttleXpress");
  EXPECT_EQ(in->devices()[0].bank, "brows");

  FakeDocument doc;
  doc.values["action:frontalis_inner_l"] = 0.1;
  ASSERT_TRUE(in->inject("xpress", "Dial", 10).ok());  // the counter's first value: a reference
  LiveFrame f = in->update(doc.state(), 1 / 60.0);
  EXPECT_TRUE(f.changes.empty());
  ASSERT_TRUE(in->inject("xpress", "Dial", 13).ok());  // three detents clockwise
  f = in->update(doc.state(), 1 / 60.0);
  // The profile: gain 0.02, acceleration 1.5, all four brow actions from their own values.
  EXPECT_DOUBLE_EQ(changeOf(f, "action:frontalis_inner_l"), 0.1 + 0.02 * std::pow(3.0, 1.5));
  EXPECT_DOUBLE_EQ(changeOf(f, "action:frontalis_outer_r"), 0.02 * std::pow(3.0, 1.5));
  doc.apply(f);

  // A slider moved by the user: the jog goes on from there.
  doc.values["action:frontalis_inner_l"] = 0.5;
  ASSERT_TRUE(in->inject("xpress", "Dial", 12).ok());
  f = in->update(doc.state(), 1 / 60.0);
  EXPECT_DOUBLE_EQ(changeOf(f, "action:frontalis_inner_l"), 0.5 - 0.02);

  // Button 9 is next_bank: the dial now drives the frown.
  ASSERT_TRUE(in->inject("xpress", "Button 9", 1).ok());
  ASSERT_TRUE(in->inject("xpress", "Button 9", 0).ok());
  f = in->update(doc.state(), 1 / 60.0);
  EXPECT_EQ(in->devices()[0].bank, "frown");
  ASSERT_TRUE(in->inject("xpress", "Dial", 14).ok());
  f = in->update(doc.state(), 1 / 60.0);
  EXPECT_DOUBLE_EQ(changeOf(f, "action:corrugator_l"), 0.02 * std::pow(2.0, 1.5));

  // Button 6 fires play_pause, once per press.
  ASSERT_TRUE(in->inject("xpress", "Button 6", 1).ok());
  f = in->update(doc.state(), 1 / 60.0);
  EXPECT_EQ(f.commands, std::vector<std::string>{"play_pause"});
  ASSERT_TRUE(in->inject("xpress", "Button 6", 0).ok());
  EXPECT_TRUE(in->update(doc.state(), 1 / 60.0).commands.empty());

  const Status bad = in->inject("xpress", "Knob", 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("has no control 'Knob'"), std::string::npos);
  EXPECT_FALSE(in->inject("xpress", "Button 6", 2).ok());  // outside the field's range
  std::filesystem::remove_all(user);
}

TEST(HidLiveInput, LearnIgnoresJitterBindsTheMovedControlAndSavesIt) {
  const auto user = tempDir("learn");
  LiveInput in = withVirtualBox(user);
  VirtualDialBox box;
  FakeDocument doc;
  box.setFader(1, 100);
  feed(in, box);
  doc.apply(in.update(doc.state(), 1 / 60.0));

  // An absolute fader: two counts of noise bind nothing, a real move binds it.
  in.beginLearn("emphasis:forehead_1");
  box.setFader(1, 102);
  feed(in, box);
  LiveFrame f = in.update(doc.state(), 1 / 60.0);
  EXPECT_FALSE(f.learned);
  box.turn(0, 1);  // one detent of a knob: not enough either
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  EXPECT_FALSE(f.learned);
  EXPECT_TRUE(f.changes.empty()) << "while learning, devices move nothing";
  box.setFader(1, 140);
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  ASSERT_TRUE(f.learned);
  EXPECT_EQ(f.learned->control, "Slider #2");
  EXPECT_EQ(f.learned->mode, BindingMode::Absolute);
  EXPECT_FALSE(in.learning());
  const auto saved = user / "mimic_virtual_dial_box.json";
  EXPECT_EQ(f.learned->savedTo, saved);
  Expected<Profile> p = loadProfile(saved);
  ASSERT_TRUE(p.ok()) << p.error().message;
  const Binding& b = p->bindings.back();
  EXPECT_EQ(b.control, "Slider #2");
  EXPECT_EQ(b.target, "emphasis:forehead_1");
  EXPECT_EQ(b.mode, BindingMode::Absolute);
  EXPECT_EQ(b.rangeMax, 2.0);
  EXPECT_TRUE(b.softTakeover);
  EXPECT_EQ(p->bindings.size(), VirtualDialBox::builtInProfile()->bindings.size() + 1);

  // Soft takeover: the fader at 200/255 of [0, 2] waits for the value 1.0 and shows where it is.
  box.setFader(1, 200);
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  EXPECT_TRUE(f.changes.empty());
  std::vector<Mapper::KnobState> knobs = in.knobsFor("emphasis:forehead_1");
  ASSERT_EQ(knobs.size(), 1u);
  EXPECT_FALSE(knobs[0].engaged);
  EXPECT_DOUBLE_EQ(knobs[0].knob, 2.0 * 200 / 255);
  box.setFader(1, 128);  // crosses 1.0
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  EXPECT_DOUBLE_EQ(changeOf(f, "emphasis:forehead_1"), 2.0 * 128 / 255);
  EXPECT_TRUE(in.knobsFor("emphasis:forehead_1")[0].engaged);

  // An encoder: relative, replacing the knob's old binding (Dial #4 drove frontalis_inner_r).
  in.beginLearn("action:procerus");
  box.turn(3, 2);
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  ASSERT_TRUE(f.learned);
  EXPECT_EQ(f.learned->control, "Dial #4");
  EXPECT_EQ(f.learned->mode, BindingMode::Relative);
  box.turn(3, 5);
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  EXPECT_DOUBLE_EQ(changeOf(f, "action:procerus"), 5 * 0.02);
  for (const ParameterChange& c : f.changes) EXPECT_NE(c.target, "action:frontalis_inner_r");
  // The second learn extended the user's file rather than starting over.
  p = loadProfile(saved);
  ASSERT_TRUE(p.ok());
  int sliders = 0, dial4 = 0;
  for (const Binding& x : p->bindings) {
    sliders += x.control == "Slider #2";
    dial4 += x.control == "Dial #4";
  }
  EXPECT_EQ(sliders, 1);
  EXPECT_EQ(dial4, 1);

  // A command target takes a button press; cancel leaves everything as it was.
  in.beginLearn("command:key_pose");
  in.cancelLearn();
  box.click(7);
  feed(in, box);
  f = in.update(doc.state(), 1 / 60.0);
  EXPECT_FALSE(f.learned);
  EXPECT_EQ(f.commands, std::vector<std::string>{"preset:scepticism"});
  std::filesystem::remove_all(user);
}

TEST(HidLiveInput, LearnMakesASpringReturnRingARateAndSavesACopyOfTheShippedProfile) {
  const auto user = tempDir("ring");
  Expected<LiveInput> in = LiveInput::create(options(user));
  ASSERT_TRUE(in.ok());
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  DeviceIdentity id{rec->vendor, rec->product, "", -1, 0, 0};
  ASSERT_TRUE(in->attach("xpress", "ShuttleXpress", rec->descriptor, id).ok());
  FakeDocument doc;
  ASSERT_TRUE(in->inject("xpress", "Wheel", 0).ok());
  in->update(doc.state(), 0.1);
  in->beginLearn("age");
  ASSERT_TRUE(in->inject("xpress", "Wheel", 5).ok());
  const LiveFrame f = in->update(doc.state(), 0.1);
  ASSERT_TRUE(f.learned);
  EXPECT_TRUE(f.learned->rate);
  EXPECT_EQ(f.learned->savedTo, user / "contour_shuttlexpress.json");
  Expected<Profile> p = loadProfile(user / "contour_shuttlexpress.json");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->name, "Contour ShuttleXpress");
  EXPECT_EQ(p->banks.size(), 5u);  // the shipped profile, extended
  // The ring held at 5/7: age moves at gain x deflection per second.
  const LiveFrame g = in->update(doc.state(), 0.5);
  const double deflection = (5.0 / 7.0 - 0.1) / 0.9;
  EXPECT_NEAR(changeOf(g, "age"), 30.0 + 40.0 * deflection * 0.5, 1e-9);
  // A fresh LiveInput finds the learned profile first.
  Expected<LiveInput> again = LiveInput::create(options(user));
  ASSERT_TRUE(again->attach("xpress", "ShuttleXpress", rec->descriptor, id).ok());
  EXPECT_EQ(again->devices()[0].profile, "Contour ShuttleXpress");
  std::filesystem::remove_all(user);
}

TEST(HidLiveInput, ATakeRecordsReducedKeysAndRevertsBitForBit) {
  const auto user = tempDir("take");
  LiveInput in = withVirtualBox(user);
  VirtualDialBox box;
  FakeDocument doc;
  doc.playing = true;
  in.startTake();
  ASSERT_TRUE(in.recording());
  // Ten frames of one detent each, then ten held: a ramp and a plateau.
  for (int frame = 1; frame <= 20; ++frame) {
    doc.frame = frame;
    if (frame <= 10) box.turn(0, 1);
    feed(in, box);
    LiveFrame f = in.update(doc.state(), 1 / 24.0);
    // The document still says 0 (its channel plays under the take): the take goes on anyway.
    if (frame <= 10) {
      EXPECT_DOUBLE_EQ(changeOf(f, "action:zygomatic_major_l"), 0.02 * frame);
    }
  }
  std::unique_ptr<SceneTake> take = in.finishTake({0.005, 1 / 24.0});
  ASSERT_TRUE(take);
  EXPECT_FALSE(in.recording());
  EXPECT_EQ(take->samplesRecorded().at("action:zygomatic_major_l"), 20u);
  // A ramp and a plateau: three keys (start, knee, end), not twenty.
  EXPECT_EQ(take->keysWritten().at("action:zygomatic_major_l"), 3u);

  Scene scene;
  scene.channels.push_back({{ChannelKind::Age, ""}, Curve{}});
  scene.channels[0].curve.keys.push_back(Key{});
  scene.channels[0].curve.keys[0].value = 40.0;
  const Scene before = scene;
  ASSERT_TRUE(take->apply(scene).ok());
  const Channel* c = scene.findChannel({ChannelKind::Action, "zygomatic_major_l"});
  ASSERT_TRUE(c);
  for (int frame = 1; frame <= 20; ++frame)
    EXPECT_NEAR(evaluateCurve(c->curve, (frame - 1) / 24.0), 0.02 * std::min(frame, 10), 1e-3);
  take->revert(scene);
  EXPECT_TRUE(scene == before);

  // Not playing: nothing recorded.
  doc.playing = false;
  in.startTake();
  box.turn(0, 3);
  feed(in, box);
  in.update(doc.state(), 1 / 24.0);
  EXPECT_EQ(in.finishTake(), nullptr);
  std::filesystem::remove_all(user);
}

TEST(HidLiveInput, AVanishingDeviceIsForgottenCleanly) {
  const auto user = tempDir("gone");
  LiveInput in = withVirtualBox(user);
  VirtualDialBox box;
  FakeDocument doc;
  in.beginLearn("age");
  in.startTake();
  box.turn(0, 1);
  feed(in, box);
  in.detach(VirtualDialBox::key());
  EXPECT_FALSE(in.attached(VirtualDialBox::key()));
  // Late reports of the device, a poll, an injected event: no crash, a clear error.
  for (const auto& r : box.takeReports()) in.report(VirtualDialBox::key(), r, 0);
  const LiveFrame f = in.update(doc.state(), 1 / 60.0);
  EXPECT_TRUE(f.changes.empty());
  const Status st = in.inject(VirtualDialBox::key(), "Dial", 1);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("no device 'virtual'"), std::string::npos);
  EXPECT_EQ(in.finishTake(), nullptr);
  EXPECT_TRUE(in.devices().empty());
  // A descriptor that does not parse is refused with its reason.
  const std::vector<uint8_t> truncated = {0x05, 0x01, 0x09};
  const Status bad = in.attach("bad", "broken box", truncated, DeviceIdentity{});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("broken box: report descriptor"), std::string::npos);
  std::filesystem::remove_all(user);
}

TEST(HidKeymap, DefaultsOverridesAndRefusals) {
  const Keymap k = Keymap::defaults();
  EXPECT_EQ(k.command({"Space"}), "play_pause");
  EXPECT_EQ(k.command({"K"}), "key_pose");
  EXPECT_EQ(k.command({"R"}), "record");
  EXPECT_EQ(k.command(KeyChord{"Left", true}), "step:-10");
  EXPECT_EQ(k.command({"7"}), "preset:really");
  EXPECT_EQ(k.command({"Escape"}), "cancel_learn");
  EXPECT_FALSE(k.command({"F"}));  // the viewer's frame all
  // The shipped file is the built-in one.
  Expected<std::string> shipped =
      readFile(std::filesystem::path(MIMIC_SOURCE_DIR) / "data/keymap.json");
  ASSERT_TRUE(shipped.ok());
  Keymap fromFile;
  ASSERT_TRUE(fromFile.overlay(*shipped, "keymap.json").ok());
  EXPECT_EQ(fromFile.bindings(), k.bindings());

  Keymap user = k;
  ASSERT_TRUE(user.overlay(R"({"format": "mimic-keymap", "version": 1,
      "keys": {"Space": "", "P": "play_pause", "Ctrl+Shift+K": "key_pose"}})",
                           "mine.json")
                  .ok());
  EXPECT_FALSE(user.command({"Space"}));
  EXPECT_EQ(user.command({"P"}), "play_pause");
  EXPECT_EQ(user.command(KeyChord{"K", true, true}), "key_pose");
  EXPECT_EQ(user.command({"K"}), "key_pose");

  Keymap refused = k;
  const Status st = refused.overlay(R"({"format": "mimic-keymap", "version": 1,
      "keys": {"Ctrl+S": "record", "Q": "explode", "Hyper+X": "record"}})",
                                    "bad.json");
  ASSERT_FALSE(st.ok());
  const std::string& m = st.error().message;
  EXPECT_NE(m.find("bad.json: /keys/Ctrl+S: Ctrl+S is the viewer's own (save)"), std::string::npos)
      << m;
  EXPECT_NE(m.find("'explode' is not a command"), std::string::npos) << m;
  EXPECT_NE(m.find("'Hyper' in 'Hyper+X' is not a modifier"), std::string::npos) << m;
  EXPECT_EQ(refused.bindings(), k.bindings());  // nothing changed

  std::string problem;
  const auto dir = tempDir("keymap");
  std::ofstream(dir / "keymap.json") << "{ not json";
  const Keymap loaded = Keymap::load(dir / "keymap.json", &problem);
  EXPECT_NE(problem.find("keymap.json"), std::string::npos);
  EXPECT_EQ(loaded.bindings(), k.bindings());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mimic::hid
