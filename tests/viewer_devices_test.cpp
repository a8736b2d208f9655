// Devices in the viewer (viewer_devices.h), through the offscreen viewer and its scripts: a
// Shuttle recording and synthetic events through the live path move the bound sliders by the
// profile's gain; learn binds the moved control and ignores jitter; the virtual dial box goes
// through the same path; keys run the keymap's commands; a recorded take writes reduced keys
// and one undo removes it bit for bit; a device that goes away mid-session is an error message,
// not a crash. (No test opens a real device: /dev/uhid is not available here, see
// hid_transport_test.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <thread>

#include "mimic/hid/device_manager.h"
#include "mimic/hid/mapping.h"
#include "mimic/hid/recording.h"
#include "mimic/mask/mask_io.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "scripted_hid_backend.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

std::filesystem::path tempDir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("viewer_devices_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

class ViewerDevicesTest : public SharedViewerSuite<ViewerDevicesTest> {
 protected:
  static void SetUpTestSuite() {
    std::filesystem::remove_all(tempDir());
    Scene scene;
    scene.frameEnd = 48;
    Expected<ViewerDocument> doc = ViewerDocument::create(scene, referenceMask());
    ASSERT_TRUE(doc.ok());
    ViewerOptions options;
    options.devices.profileFolders = {std::filesystem::path(MIMIC_SOURCE_DIR) / "data/devices",
                                      tempDir() / "user"};
    options.devices.userFolder = tempDir() / "user";
    options.devices.keymapFile = tempDir() / "no-keymap.json";
    open(std::move(doc), 900, 600, options, tempDir());
  }
  ScriptSummary run(const std::string& text) {
    ScriptSummary s = runScriptText(*host_, text);
    EXPECT_TRUE(s.ok) << s.message;
    return s;
  }
  double amplitude(const std::string& id) { return doc().poseValue({ChannelKind::Action, id}); }
  void reset() {
    while (doc().undo()) {
    }
    doc().setFrame(doc().scene().frameStart);
    host_->viewer().setPlaying(false);
  }
};

TEST_F(ViewerDevicesTest, AShuttleRecordingAndItsEventsMoveTheBoundSliders) {
  reset();
  const std::string file = MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid";
  run("hid replay " + file);
  const std::string key = "replay:shuttlexpress.hid";
  ASSERT_TRUE(host_->viewer().devices().input().attached(key));
  // The recording: the jog 3 detents right and 1 back, one report a frame (50 ms apart), in
  // the brows bank (0.02 a detent, acceleration 1.5: 1^1.5 = 1), then button 5: previous bank.
  const double before = amplitude("frontalis_inner_l");
  EXPECT_NEAR(before, 2 * 0.02, 1e-12);
  EXPECT_EQ(before, amplitude("frontalis_outer_r"));
  auto bankOf = [&] {
    for (const auto& d : host_->viewer().devices().input().devices())
      if (d.key == key) return d.bank;
    return std::string("gone");
  };
  EXPECT_EQ(bankOf(), "age");
  run("press B");  // next bank, from the keyboard: back to the brows
  EXPECT_EQ(bankOf(), "brows");
  // One more report through the live path: the counter 4 detents on from its last value.
  const auto views = host_->viewer().devices().input().devices();
  int32_t counter = 0;
  for (const auto& d : views)
    if (d.key == key)
      for (const auto& c : d.controls)
        if (c.name == "Dial") counter = c.raw;
  run("hid event " + key + " Dial " + std::to_string((counter + 4) % 256));
  EXPECT_NEAR(amplitude("frontalis_inner_l"), std::min(1.0, before + 0.02 * std::pow(4.0, 1.5)),
              1e-12);
  EXPECT_NEAR(amplitude("frontalis_outer_l"), amplitude("frontalis_inner_l"), 1e-12);
  // Slider edits, not keys: the scene has no channels.
  EXPECT_TRUE(doc().scene().channels.empty());
}

TEST_F(ViewerDevicesTest, VirtualKnobsButtonsAndKeysGoThroughTheSamePath) {
  reset();
  run("virtual knob 1 10");
  EXPECT_DOUBLE_EQ(amplitude("zygomatic_major_l"), 10 * 0.02);  // the box's profile: 0.02/detent
  run("virtual knob 1 -3");
  EXPECT_NEAR(amplitude("zygomatic_major_l"), 7 * 0.02, 1e-12);
  // The turn, in two movements less than a second apart, is one undo entry.
  ASSERT_TRUE(doc().undo());
  EXPECT_EQ(amplitude("zygomatic_major_l"), 0.0);
  // Button 5: preset surprise; key 1: preset neutral.
  run("virtual button 5");
  const Expression* surprise = doc().mask().findExpression("surprise");
  ASSERT_TRUE(surprise);
  for (const auto& [id, a] : surprise->amplitudes) EXPECT_NEAR(amplitude(id), a, 1e-12) << id;
  run("press 1");
  for (const auto& [id, a] : surprise->amplitudes) EXPECT_EQ(amplitude(id), 0.0) << id;
  // Arrows step the playhead; Space plays; K keys the pose.
  const int f0 = doc().frame();
  run("press Right\npress Shift+Right");
  EXPECT_EQ(doc().frame(), f0 + 11);
  run("virtual knob 7 5\npress K");
  const Channel* jaw = doc().scene().findChannel({ChannelKind::Action, "jaw_open"});
  ASSERT_TRUE(jaw);
  EXPECT_DOUBLE_EQ(jaw->curve.keys.at(0).value, 0.1);
  run("press Space");
  EXPECT_TRUE(host_->viewer().playing());
  run("press Space");
  EXPECT_FALSE(host_->viewer().playing());
  // The playhead knob.
  run("virtual knob 8 -4");
  EXPECT_EQ(doc().frame(), f0 + 7);
  Expected<Script> bad = parseScript("press Hyper+K", "t.script");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("t.script:1: press:"), std::string::npos);
}

TEST_F(ViewerDevicesTest, LearnBindsTheMovedControlNotTheJitteringOne) {
  reset();
  run("virtual fader 3 60\nvirtual knob 6 1\nlearn emphasis:forehead_2\n"
      "virtual fader 3 62\nvirtual knob 6 1");
  ViewerDevices& devices = host_->viewer().devices();
  EXPECT_TRUE(devices.input().learning()) << "two counts of a fader and a detent bind nothing";
  run("virtual knob 6 1");  // the second detent the same way: an encoder
  EXPECT_FALSE(devices.input().learning());
  EXPECT_NE(host_->viewer().status().find("learned: Mimic virtual dial box Dial #6 -> "
                                          "emphasis:forehead_2 (as an encoder)"),
            std::string::npos)
      << host_->viewer().status();
  const auto saved = tempDir() / "user" / "mimic_virtual_dial_box.json";
  Expected<hid::Profile> p = hid::loadProfile(saved);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->bindings.back().control, "Dial #6");
  EXPECT_EQ(p->bindings.back().target, "emphasis:forehead_2");
  // The learned knob now drives the emphasis by 0.05 a detent, and no longer corrugator_r.
  const double e0 = doc().poseValue({ChannelKind::Emphasis, "forehead_2"});
  const double c0 = amplitude("corrugator_r");
  run("virtual knob 6 4");
  EXPECT_NEAR(doc().poseValue({ChannelKind::Emphasis, "forehead_2"}), e0 + 4 * 0.05, 1e-12);
  EXPECT_EQ(amplitude("corrugator_r"), c0);
  // Esc cancels learn mode.
  run("learn age\npress Escape");
  EXPECT_FALSE(devices.input().learning());
  Expected<Script> bad = parseScript("learn action:nope", "t.script");
  ASSERT_TRUE(bad.ok());
  const ScriptSummary s = runScript(*bad, *host_);
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.badInput);
  EXPECT_NE(s.message.find("unknown facial action 'nope'"), std::string::npos) << s.message;
}

// Learn mode as a mode (L): a click on a slider arms it without setting its value, the moved
// control binds, and the mode stays on for the next slider until L again.
TEST_F(ViewerDevicesTest, LearnModeClicksArmSlidersWithoutMovingThem) {
  reset();
  ViewerDevices& devices = host_->viewer().devices();
  const std::string first = doc().mask().actions.front().id;
  const std::string slider = "action:" + first;
  // Outside learn mode a click in the middle of a slider sets it (to about half its range).
  run("click-slider " + slider);
  EXPECT_NEAR(amplitude(first), 0.5 * kMaxActionAmplitude, 0.1 * kMaxActionAmplitude);
  reset();
  ASSERT_EQ(amplitude(first), 0.0);
  const double age = doc().pose().age;

  run("press L");
  EXPECT_TRUE(devices.learnMode());
  run("click-slider " + slider);
  ASSERT_TRUE(devices.input().learning());
  EXPECT_EQ(*devices.input().learning(), slider);
  EXPECT_EQ(amplitude(first), 0.0) << "learn mode's click must not move the slider";
  EXPECT_FALSE(doc().canUndo());
  run("virtual knob 4 2");  // two detents one way: an encoder
  EXPECT_FALSE(devices.input().learning());
  EXPECT_NE(host_->viewer().status().find("-> " + slider + " (as an encoder)"), std::string::npos)
      << host_->viewer().status();
  EXPECT_TRUE(devices.learnMode()) << "the mode stays on for the next slider";

  run("click-slider age");
  ASSERT_TRUE(devices.input().learning());
  EXPECT_EQ(*devices.input().learning(), "age");
  EXPECT_EQ(doc().pose().age, age);
  run("press L");  // off, and the learn that waited is cancelled
  EXPECT_FALSE(devices.learnMode());
  EXPECT_FALSE(devices.input().learning());

  // The knob learned in the mode drives the action; the age stayed unbound.
  const double a0 = amplitude(first);
  run("virtual knob 4 3");
  EXPECT_GT(amplitude(first), a0);
  EXPECT_EQ(doc().pose().age, age);

  Expected<Script> bad = parseScript("click-slider emphasis:nope", "t.script");
  ASSERT_TRUE(bad.ok());
  const ScriptSummary s = runScript(*bad, *host_);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("click-slider: no slider 'emphasis:nope' on screen"), std::string::npos)
      << s.message;
}

TEST_F(ViewerDevicesTest, ARecordedTakeWritesReducedKeysAndOneUndoRemovesIt) {
  reset();
  const Scene before = doc().scene();
  const Pose poseBefore = doc().pose();
  // 1/24 s frames: one scene frame per drawn frame.
  std::string script = "record start\n";
  for (int i = 0; i < 12; ++i) script += "virtual knob 7 1\n";
  script += "frames 12\nrecord stop\n";
  Expected<Script> s = parseScript(script, "take.script");
  ASSERT_TRUE(s.ok());
  ScriptOptions o;
  o.frameTime = 1.0 / 24.0;
  const ScriptSummary r = runScript(*s, *host_, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(host_->viewer().devices().recording());
  EXPECT_FALSE(host_->viewer().playing());
  const Channel* jaw = doc().scene().findChannel({ChannelKind::Action, "jaw_open"});
  ASSERT_TRUE(jaw);
  // A ramp of 12 frames and a plateau of 12: a handful of linear keys, not 24 (plus the
  // punch-in key that holds the old value a frame before).
  EXPECT_GE(jaw->curve.keys.size(), 3u);
  EXPECT_LE(jaw->curve.keys.size(), 6u);
  EXPECT_NEAR(jaw->curve.keys.back().value, 12 * 0.02, 1e-9);
  EXPECT_NE(doc().undoLabel().find("record take (1 channel"), std::string::npos)
      << doc().undoLabel();
  ASSERT_TRUE(doc().undo());
  EXPECT_TRUE(doc().scene() == before) << "one undo removes the whole take, bit for bit";
  EXPECT_TRUE(doc().pose() == poseBefore);
  ASSERT_TRUE(doc().redo());
  EXPECT_TRUE(doc().scene().findChannel({ChannelKind::Action, "jaw_open"}));
}

TEST_F(ViewerDevicesTest, ADeviceThatGoesAwayIsAMessageNotACrash) {
  reset();
  run("hid replay " MIMIC_TEST_DATA_DIR "/hid/shuttlepro_v2.hid");
  ViewerDevices& devices = host_->viewer().devices();
  const std::string key = "replay:shuttlepro_v2.hid";
  ASSERT_TRUE(devices.input().attached(key));
  run("record start\nframes 2");
  devices.input().detach(key);  // unplugged mid-take
  run("frames 2\nrecord stop");
  Expected<Script> s = parseScript("hid event " + key + " Dial 3", "gone.script");
  ASSERT_TRUE(s.ok());
  const ScriptSummary r = runScript(*s, *host_);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no device '" + key + "'"), std::string::npos) << r.message;
  // The viewer goes on.
  run("virtual knob 1 2");
  EXPECT_NEAR(amplitude("zygomatic_major_l"), 0.04, 1e-12);
}

TEST_F(ViewerDevicesTest, ThePanelsControlsComeFromTheDeviceManager) {
  reset();
  // A Shuttle behind a scripted kernel (no sysfs node: a second descriptor read there fails).
  auto backend = std::make_shared<hid::testing::ScriptedBackend>();
  Expected<hid::HidRecording> rec =
      hid::loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  hid::DeviceInfo info;
  info.path = "/dev/hidraw41";
  info.identity.vendor = 0x0b33;
  info.identity.product = 0x0020;
  info.product = "ShuttleXpress";
  backend->plug(info, rec->descriptor);
  ViewerDeviceOptions o;
  o.liveDevices = true;
  o.hidBackend = backend;
  o.profileFolders = {std::filesystem::path(MIMIC_SOURCE_DIR) / "data/devices"};
  o.userFolder = tempDir() / "user";
  o.keymapFile = tempDir() / "no-keymap.json";
  Expected<std::unique_ptr<ViewerDevices>> made = ViewerDevices::create(o);
  ASSERT_TRUE(made.ok()) << made.error().message;
  ViewerDevices& devices = **made;
  Viewer& viewer = host_->viewer();
  devices.update(viewer, 1 / 60.0);
  const std::string key = hid::deviceKey(info.identity, info.path);
  ASSERT_TRUE(devices.input().attached(key)) << viewer.status();
  ASSERT_TRUE(devices.manager());
  const hid::ReportDescriptor* desc = devices.manager()->descriptorFor(key);
  ASSERT_TRUE(desc);
  EXPECT_EQ(backend->node(info.path).descriptorReads, 1) << "read once, by the manager";
  // The panel's rows are the controls of the manager's parsed descriptor.
  const hid::ControlDecoder decoder = hid::ControlDecoder::create(*desc, 0x0b33, 0x0020);
  std::vector<std::string> expected, shown;
  for (const hid::Control& c : decoder.controls()) expected.push_back(c.name);
  for (const hid::LiveDeviceView& d : devices.input().devices())
    if (d.key == key) {
      EXPECT_EQ(d.profile, "Contour ShuttleXpress");
      for (const hid::LiveControlView& c : d.controls) shown.push_back(c.name);
    }
  EXPECT_EQ(shown, expected);
  EXPECT_NE(std::find(shown.begin(), shown.end(), "Dial"), shown.end());
  // The jog, through the manager's I/O thread, moves the brows bank's sliders.
  backend->send(info.path, {0, 10, 0, 0, 0});
  ASSERT_TRUE(backend->waitIdle(info.path));
  devices.update(viewer, 1 / 60.0);
  backend->send(info.path, {0, 13, 0, 0, 0});
  ASSERT_TRUE(backend->waitIdle(info.path));
  devices.update(viewer, 1 / 60.0);
  EXPECT_NEAR(amplitude("frontalis_inner_l"), 0.02 * std::pow(3.0, 1.5), 1e-12);
  // Unplugged: detached, said on the status line, the viewer goes on.
  backend->unplug(info.path);
  // The I/O thread stops on its own time after the failed read: update until it is gone.
  for (int i = 0; i < 500 && devices.input().attached(key); ++i) {
    devices.update(viewer, 1 / 60.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_FALSE(devices.input().attached(key));
  EXPECT_NE(viewer.status().find("removed /dev/hidraw41"), std::string::npos) << viewer.status();
  reset();
}

}  // namespace
}  // namespace mimic
