// The DeviceManager's logic (device_manager.h) through a backend that plays the kernel
// (scripted_hid_backend.h): reports through the I/O thread in order, coalesced per frame and
// mapped with the device's profile; a device that vanishes mid-read, its removal said once, the
// other device unaffected, its re-arrival with its bindings; double arrivals opened once;
// permission and busy errors retried on the documented backoff (a fake clock, no sleeping),
// other errors not; a flooded queue that says what it dropped and loses nothing it accepted;
// destruction with every reader blocked joining in one read timeout. The hidapi calls
// themselves need a real device (hid_transport_test, with /dev/uhid).
#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <thread>

#include "mimic/hid/device_manager.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/virtual_device.h"
#include "scripted_hid_backend.h"

namespace mimic::hid {
namespace {

using testing::FakeClock;
using testing::ScriptedBackend;

HidRecording shuttle() {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  EXPECT_TRUE(rec.ok()) << (rec.ok() ? "" : rec.error().message);
  return rec.ok() ? *rec : HidRecording{};
}

DeviceInfo shuttleInfo(const std::string& path, const std::string& serial = "") {
  DeviceInfo info;
  info.path = path;
  info.identity.vendor = 0x0b33;
  info.identity.product = 0x0020;
  info.identity.serial = serial;
  info.identity.usagePage = 0x0c;
  info.identity.usage = 0x01;
  info.product = "ShuttleXpress";
  return info;
}

DeviceInfo dialBoxInfo(const std::string& path) {
  DeviceInfo info;
  info.path = path;
  info.identity = VirtualDialBox::identity();
  info.product = "dial box";
  return info;
}

// A jog-only Shuttle report: the ring at rest, the counter at `jog`, no button.
std::vector<uint8_t> jog(uint8_t counter) {
  return {0, counter, 0, 0, 0};
}

struct Rig {
  FakeClock clock;
  std::shared_ptr<ScriptedBackend> backend = std::make_shared<ScriptedBackend>(&clock);
  std::unique_ptr<DeviceManager> manager;
  std::vector<std::string> messages;

  void start(DeviceManager::Options o = {}) {
    o.backend = backend;
    o.clock = clock.function();
    if (o.profileFolders.empty()) o.profileFolders = {MIMIC_SOURCE_DIR "/data/devices"};
    Expected<std::unique_ptr<DeviceManager>> m = DeviceManager::create(o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    manager = std::move(*m);
  }
  ManagerFrame poll() {
    ManagerFrame f = manager->poll(1.0 / 60.0);
    messages.insert(messages.end(), f.messages.begin(), f.messages.end());
    return f;
  }
  size_t said(const std::string& part) const {
    size_t n = 0;
    for (const std::string& m : messages) n += m.find(part) != std::string::npos;
    return n;
  }
};

const DeviceFrame* frameOf(const ManagerFrame& f, const std::string& key) {
  for (const DeviceFrame& d : f.devices)
    if (d.key == key) return &d;
  return nullptr;
}

double detents(const DeviceFrame& d) {
  double sum = 0.0;
  for (const ControlEvent& e : d.events)
    if (e.kind == ControlKind::Relative) sum += e.value;
  return sum;
}

TEST(HidDeviceManager, ReportsComeThroughTheIoThreadInOrderCoalescedAndMapped) {
  Rig rig;
  rig.start();
  const HidRecording rec = shuttle();
  const DeviceInfo info = shuttleInfo("/dev/hidraw1");
  const std::string key = deviceKey(info.identity, info.path);
  rig.backend->plug(info, rec.descriptor);
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 1u);
  EXPECT_EQ(rig.said("opened /dev/hidraw1 (ShuttleXpress, profile Contour ShuttleXpress)"), 1u);
  const double t0 = rig.clock.seconds();
  // The recording's first five reports: the jog counter fe, ff, 00, 01, 00 (the first only
  // sets the reference: +1 +1 +1 -1), each stamped with the clock when its read returned.
  for (size_t i = 0; i < 5; ++i) {
    rig.clock.set(t0 + rec.events[i].microseconds * 1e-6);
    rig.backend->send(info.path, rec.events[i].bytes);
    ASSERT_TRUE(rig.backend->waitIdle(info.path));
  }
  const ManagerFrame f = rig.poll();
  const DeviceFrame* d = frameOf(f, key);
  ASSERT_TRUE(d);
  ASSERT_EQ(rig.manager->lastRawReports().size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const DeviceManager::RawReport& r = rig.manager->lastRawReports()[i];
    EXPECT_EQ(r.key, key);
    EXPECT_EQ(r.bytes, rec.events[i].bytes) << i;
    EXPECT_NEAR(double(r.microseconds), double(rec.events[i].microseconds), 1.0) << i;
  }
  // One frame: the ring's first position (centred, at rest: 0.5) and one Dial event of +2
  // detents; the brows bank's four bindings moved by gain * 2^acceleration = 0.02 * 2^1.5 (the
  // ring at rest, inside its dead zone, moves no playhead).
  ASSERT_EQ(d->events.size(), 2u);
  ASSERT_TRUE(d->controls);
  EXPECT_EQ((*d->controls)[d->events[0].control].name, "Wheel");
  EXPECT_DOUBLE_EQ(d->events[0].value, 0.5);
  EXPECT_EQ((*d->controls)[d->events[1].control].name, "Dial");
  EXPECT_DOUBLE_EQ(d->events[1].value, 2.0);
  ASSERT_EQ(d->output.changes.size(), 4u);
  for (const ParameterChange& c : d->output.changes) {
    EXPECT_EQ(c.target.rfind("action:frontalis_", 0), 0u) << c.target;
    EXPECT_NEAR(c.value, 0.02 * std::pow(2.0, 1.5), 1e-12) << c.target;
  }
  EXPECT_EQ(d->droppedReports, 0u);
  // A press and release of Button 6 inside one frame: both edges kept, the command once.
  rig.backend->send(info.path, {0, 0, 0, 0x20, 0});
  rig.backend->send(info.path, {0, 0, 0, 0x00, 0});
  ASSERT_TRUE(rig.backend->waitIdle(info.path));
  const ManagerFrame g = rig.poll();
  d = frameOf(g, key);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->events.size(), 2u);
  EXPECT_EQ((*d->controls)[d->events[0].control].name, "Button 6");
  EXPECT_EQ(d->events[0].value, 1.0);
  EXPECT_EQ(d->events[1].value, 0.0);
  EXPECT_EQ(d->output.commands, std::vector<std::string>{"play_pause"});
  // The parsed descriptor the viewer attaches is the device's.
  const ReportDescriptor* desc = rig.manager->descriptorFor(key);
  ASSERT_TRUE(desc);
  EXPECT_EQ(desc->bytes, rec.descriptor);
  EXPECT_EQ(rig.backend->node(info.path).descriptorReads, 1);
  EXPECT_FALSE(rig.manager->descriptorFor("nope"));
}

TEST(HidDeviceManager, WithoutDecodingOnlyTheRawReportsAndTheDescriptorComeThrough) {
  Rig rig;
  DeviceManager::Options o;
  o.decode = false;
  rig.start(o);
  const HidRecording rec = shuttle();
  const DeviceInfo info = shuttleInfo("/dev/hidraw1");
  const std::string key = deviceKey(info.identity, info.path);
  rig.backend->plug(info, rec.descriptor);
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 1u);
  EXPECT_EQ(rig.said("opened /dev/hidraw1 (ShuttleXpress)"), 1u) << "no profile is chosen";
  for (size_t i = 0; i < 5; ++i) rig.backend->send(info.path, rec.events[i].bytes);
  rig.backend->send(info.path, {0, 0, 0, 0x20, 0});  // a button press: no command either
  ASSERT_TRUE(rig.backend->waitIdle(info.path));
  const ManagerFrame f = rig.poll();
  const DeviceFrame* d = frameOf(f, key);
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->events.empty());
  EXPECT_TRUE(d->output.changes.empty());
  EXPECT_TRUE(d->output.commands.empty());
  EXPECT_FALSE(d->controls);
  EXPECT_FALSE(rig.manager->mapperFor(key));
  // Every report, in order, for the caller to decode; and the parsed descriptor to decode with.
  ASSERT_EQ(rig.manager->lastRawReports().size(), 6u);
  for (size_t i = 0; i < 5; ++i)
    EXPECT_EQ(rig.manager->lastRawReports()[i].bytes, rec.events[i].bytes);
  const ReportDescriptor* desc = rig.manager->descriptorFor(key);
  ASSERT_TRUE(desc);
  EXPECT_EQ(desc->bytes, rec.descriptor);
  // Removal is still seen and said once (the I/O thread sees it on its own time).
  rig.backend->unplug(info.path);
  for (int i = 0; i < 500 && !rig.said("removed "); ++i) {
    rig.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  for (int i = 0; i < 3; ++i) rig.poll();
  EXPECT_EQ(rig.said("removed /dev/hidraw1"), 1u);
  EXPECT_TRUE(rig.manager->openDevices().empty());
}

TEST(HidDeviceManager, ADeviceThatVanishesMidReadIsClosedAndComesBackWithItsBindings) {
  Rig rig;
  rig.start();
  const HidRecording rec = shuttle();
  const DeviceInfo a = shuttleInfo("/dev/hidraw1", "A");
  const DeviceInfo b = shuttleInfo("/dev/hidraw2", "B");
  const std::string keyA = deviceKey(a.identity, a.path), keyB = deviceKey(b.identity, b.path);
  rig.backend->plug(a, rec.descriptor);
  rig.backend->plug(b, rec.descriptor);
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 2u);
  for (const DeviceInfo* i : {&a, &b}) {
    rig.backend->send(i->path, jog(10));  // the counters' reference
    ASSERT_TRUE(rig.backend->waitIdle(i->path));
  }
  rig.poll();
  // A's last report is queued, then A goes while its thread is blocked in read().
  rig.backend->send(a.path, jog(13));
  ASSERT_TRUE(rig.backend->waitIdle(a.path));
  rig.backend->unplug(a.path);
  rig.backend->send(b.path, jog(12));
  ASSERT_TRUE(rig.backend->waitIdle(b.path));
  // The I/O thread sees the failed read and stops on its own time: poll until it is said.
  double movedA = 0.0, movedB = 0.0;
  bool lastFrameOfA = false;
  for (int i = 0; i < 500 && !rig.said("removed "); ++i) {
    const ManagerFrame f = rig.poll();
    if (const DeviceFrame* da = frameOf(f, keyA)) {
      movedA += detents(*da);
      lastFrameOfA = !da->controls;  // the removal frame has no controls
    }
    if (const DeviceFrame* db = frameOf(f, keyB)) movedB += detents(*db);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_TRUE(lastFrameOfA) << "the removed device's last frame is delivered";
  EXPECT_DOUBLE_EQ(movedA, 3.0) << "the report queued before the failed read";
  EXPECT_DOUBLE_EQ(movedB, 2.0);
  EXPECT_EQ(rig.backend->node(a.path).closes, 1);
  EXPECT_EQ(rig.said("removed /dev/hidraw1 (ShuttleXpress)"), 1u);
  ASSERT_EQ(rig.manager->openDevices().size(), 1u);
  EXPECT_EQ(rig.manager->openDevices()[0].path, b.path);
  EXPECT_FALSE(rig.manager->mapperFor(keyA));
  // poll() goes on; B keeps working, A's removal is not said again.
  for (int i = 0; i < 5; ++i) {
    rig.clock.advance(0.1);
    rig.backend->send(b.path, jog(uint8_t(13 + i)));
    ASSERT_TRUE(rig.backend->waitIdle(b.path));
    const ManagerFrame g = rig.poll();
    ASSERT_TRUE(frameOf(g, keyB));
    EXPECT_DOUBLE_EQ(detents(*frameOf(g, keyB)), 1.0);
    EXPECT_FALSE(frameOf(g, keyA));
  }
  EXPECT_EQ(rig.said("removed "), 1u);
  EXPECT_EQ(rig.backend->node(b.path).closes, 0);
  // A comes back (the hotplug watch fires): opened afresh with its profile's bindings.
  rig.backend->plug(a, rec.descriptor);
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 2u);
  EXPECT_EQ(rig.backend->node(a.path).opens, 2);
  EXPECT_EQ(rig.said("opened /dev/hidraw1 (ShuttleXpress, profile Contour ShuttleXpress)"), 2u);
  ASSERT_TRUE(rig.manager->mapperFor(keyA));
  rig.backend->send(a.path, jog(50));
  rig.backend->send(a.path, jog(51));
  ASSERT_TRUE(rig.backend->waitIdle(a.path));
  const ManagerFrame h = rig.poll();
  ASSERT_TRUE(frameOf(h, keyA));
  ASSERT_EQ(frameOf(h, keyA)->output.changes.size(), 4u);
  EXPECT_EQ(frameOf(h, keyA)->output.changes[0].target, "action:frontalis_inner_l");
  EXPECT_NEAR(frameOf(h, keyA)->output.changes[0].value, 0.02, 1e-12);
}

TEST(HidDeviceManager, DoubleArrivalsOpenOnce) {
  Rig rig;
  rig.start();
  const HidRecording rec = shuttle();
  const DeviceInfo a = shuttleInfo("/dev/hidraw1", "S1");
  rig.backend->plug(a, rec.descriptor);
  rig.backend->plug(a, rec.descriptor);  // the same node announced twice
  rig.poll();
  rig.backend->fire();
  rig.poll();
  // A quick replug whose new node appears while the old is still listed: same identity and
  // serial, another path.
  rig.backend->plug(shuttleInfo("/dev/hidraw7", "S1"), rec.descriptor);
  rig.poll();
  rig.clock.advance(0.6);  // the follow-up scan after a hotplug event
  rig.poll();
  EXPECT_EQ(rig.manager->openDevices().size(), 1u);
  EXPECT_EQ(rig.backend->node(a.path).opens, 1);
  EXPECT_EQ(rig.backend->node("/dev/hidraw7").opens, 0);
  EXPECT_EQ(rig.said("opened "), 1u);
  // Without a serial the path tells two identical devices apart: both open.
  rig.backend->plug(shuttleInfo("/dev/hidraw8"), rec.descriptor);
  rig.backend->plug(shuttleInfo("/dev/hidraw9"), rec.descriptor);
  rig.poll();
  EXPECT_EQ(rig.manager->openDevices().size(), 3u);
}

// Polls every 10 ms of fake time for `seconds`.
void pollFor(Rig& rig, double seconds) {
  const double end = rig.clock.seconds() + seconds;
  while (rig.clock.seconds() < end - 1e-9) {
    rig.clock.advance(0.01);
    rig.poll();
  }
}

std::vector<double> intervals(const std::vector<double>& t) {
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return d;
}

TEST(HidDeviceManager, PermissionErrorsAreRetriedWithBackoffAndNameTheUdevRule) {
  for (const bool hotplug : {true, false}) {
    SCOPED_TRACE(hotplug ? "hotplug" : "periodic rescans");
    Rig rig;
    rig.backend->hotplug = hotplug;
    rig.start();
    EXPECT_EQ(rig.manager->hotplugActive(), hotplug);
    const DeviceInfo a = shuttleInfo("/dev/hidraw3");
    rig.backend->plug(a, shuttle().descriptor);
    rig.backend->failOpens(a.path, {EACCES, EACCES, EACCES, EACCES, EACCES, EACCES, EACCES});
    rig.poll();
    pollFor(rig, 30.0);
    const ScriptedBackend::Node n = rig.backend->node(a.path);
    // 0.25 s doubling to 8 s, then 8 s; the eighth try succeeds.
    const std::vector<double> expected = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 8.0};
    const std::vector<double> got = intervals(n.openAttempts);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-9) << i;
    EXPECT_EQ(n.opens, 1);
    EXPECT_EQ(rig.manager->openDevices().size(), 1u);
    // One message for the whole wait, naming the rule.
    EXPECT_EQ(rig.said("/dev/hidraw3: Permission denied; install the udev rule: sudo cp "
                       "data/udev/70-mimic.rules"),
              1u);
    EXPECT_EQ(rig.said("(retrying)"), 1u);
    EXPECT_EQ(rig.said("opened /dev/hidraw3"), 1u);
  }
}

TEST(HidDeviceManager, BusyIsRetriedAndAVanishedNodeIsNot) {
  Rig rig;
  rig.start();
  const HidRecording rec = shuttle();
  const DeviceInfo busy = shuttleInfo("/dev/hidraw4", "busy");
  const DeviceInfo gone = shuttleInfo("/dev/hidraw5", "gone");
  rig.backend->plug(busy, rec.descriptor);
  rig.backend->plug(gone, rec.descriptor);
  rig.backend->failOpens(busy.path, {EBUSY, EBUSY});
  rig.backend->failOpens(gone.path, {ENOENT});
  rig.poll();
  pollFor(rig, 30.0);
  const std::vector<double> busyTries = intervals(rig.backend->node(busy.path).openAttempts);
  ASSERT_EQ(busyTries.size(), 2u);
  EXPECT_NEAR(busyTries[0], 0.25, 1e-9);
  EXPECT_NEAR(busyTries[1], 0.5, 1e-9);
  EXPECT_EQ(rig.backend->node(busy.path).opens, 1);
  EXPECT_EQ(rig.said("/dev/hidraw4: Device or resource busy; another program holds the device "
                     "(retrying)"),
            1u);
  EXPECT_EQ(rig.backend->node(gone.path).openAttempts.size(), 1u) << "ENOENT is not retried";
  EXPECT_EQ(rig.said("/dev/hidraw5: No such file or directory"), 1u);
  EXPECT_EQ(rig.said("/dev/hidraw5: No such file or directory (retrying)"), 0u);
  // When it leaves and arrives again it is tried afresh.
  rig.backend->unplug(gone.path);
  rig.poll();
  rig.backend->plug(gone, rec.descriptor);
  rig.poll();
  EXPECT_EQ(rig.backend->node(gone.path).openAttempts.size(), 2u);
  EXPECT_EQ(rig.manager->openDevices().size(), 2u);
}

TEST(HidDeviceManager, AFloodedQueueSaysWhatItDroppedAndLosesNothingItAccepted) {
  Rig rig;
  DeviceManager::Options o;
  o.queueCapacity = 16;
  rig.start(o);
  const DeviceInfo box = dialBoxInfo("/dev/hidraw6");
  const std::string key = deviceKey(box.identity, box.path);
  rig.backend->plug(box, VirtualDialBox::descriptorBytes());
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 1u);
  // 100 reports of one detent each on the relative Dial, no poll() in between.
  VirtualDialBox v;
  constexpr int kSent = 100;
  for (int i = 0; i < kSent; ++i) {
    v.turn(0, 1);
    for (std::vector<uint8_t>& r : v.takeReports()) rig.backend->send(box.path, r);
  }
  ASSERT_TRUE(rig.backend->waitIdle(box.path));
  ASSERT_EQ(rig.backend->node(box.path).delivered, uint64_t(kSent));
  const ManagerFrame f = rig.poll();
  const DeviceFrame* d = frameOf(f, key);
  ASSERT_TRUE(d);
  const size_t accepted = rig.manager->lastRawReports().size();
  EXPECT_EQ(accepted, 31u) << "16 asked, rounded up to a power of two less the empty slot";
  EXPECT_EQ(d->droppedReports, uint64_t(kSent) - accepted);
  EXPECT_DOUBLE_EQ(detents(*d), double(accepted)) << "every accepted detent is in the frame";
  EXPECT_EQ(rig.said("/dev/hidraw6 (dial box): 69 reports dropped, the queue of 31 was full"), 1u);
  // Once drained, nothing more is dropped and the drop is not said again.
  v.turn(0, 3);
  for (std::vector<uint8_t>& r : v.takeReports()) rig.backend->send(box.path, r);
  ASSERT_TRUE(rig.backend->waitIdle(box.path));
  const ManagerFrame g = rig.poll();
  ASSERT_TRUE(frameOf(g, key));
  EXPECT_EQ(frameOf(g, key)->droppedReports, 0u);
  EXPECT_DOUBLE_EQ(detents(*frameOf(g, key)), 3.0);
  EXPECT_EQ(rig.said("reports dropped"), 1u);
}

TEST(HidDeviceManager, DestructionWithEveryReaderBlockedJoinsInOneReadTimeout) {
  Rig rig;
  DeviceManager::Options o;
  o.readTimeoutMs = 400;
  rig.start(o);
  const HidRecording rec = shuttle();
  std::vector<std::string> paths;
  for (int i = 0; i < 4; ++i) {
    paths.push_back("/dev/hidraw" + std::to_string(20 + i));
    rig.backend->plug(shuttleInfo(paths.back()), rec.descriptor);
  }
  rig.poll();
  ASSERT_EQ(rig.manager->openDevices().size(), 4u);
  for (const std::string& p : paths) ASSERT_TRUE(rig.backend->waitIdle(p));
  const auto start = std::chrono::steady_clock::now();
  rig.manager.reset();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Stopping and joining one device after the other would wait about one timeout each.
  EXPECT_LT(seconds, 0.8) << "4 readers blocked in 0.4 s reads";
  for (const std::string& p : paths) {
    EXPECT_EQ(rig.backend->node(p).closes, 1) << p;
    EXPECT_EQ(rig.backend->node(p).readersWaiting, 0) << p;
  }
  EXPECT_FALSE(rig.backend->watching()) << "the hotplug watch is stopped";
}

TEST(HidDeviceManager, BadDescriptorsAreIgnoredWhilePresentAndListProbes) {
  Rig rig;
  rig.start();
  DeviceInfo bad = shuttleInfo("/dev/hidraw11", "bad");
  rig.backend->plug(bad, {0xa1, 0x01});  // a collection that never ends
  rig.poll();
  pollFor(rig, 3.0);
  EXPECT_TRUE(rig.manager->openDevices().empty());
  EXPECT_EQ(rig.backend->node(bad.path).openAttempts.size(), 1u);
  EXPECT_EQ(rig.backend->node(bad.path).closes, 1) << "opened, read, closed again";
  EXPECT_EQ(rig.said("/dev/hidraw11: "), 1u);
  EXPECT_EQ(rig.said("(device ignored)"), 1u);
  // `mimic hid list`'s enumeration: the probe's errno becomes the advice.
  const DeviceInfo denied = shuttleInfo("/dev/hidraw12", "denied");
  rig.backend->plug(denied, shuttle().descriptor);
  rig.backend->failOpens(denied.path, {EACCES});
  const std::vector<DeviceInfo> list = enumerateDevices(*rig.backend, true);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_TRUE(list[0].canOpen);
  EXPECT_TRUE(list[0].whyNot.empty());
  EXPECT_FALSE(list[1].canOpen);
  EXPECT_NE(list[1].whyNot.find("data/udev/70-mimic.rules"), std::string::npos) << list[1].whyNot;
  EXPECT_FALSE(enumerateDevices(*rig.backend, false)[1].canOpen);
  EXPECT_TRUE(enumerateDevices(*rig.backend, false)[1].whyNot.empty());
}

}  // namespace
}  // namespace mimic::hid
