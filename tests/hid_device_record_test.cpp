// recordDevice (device_record.h), `mimic hid record`'s work, through a scripted kernel
// (scripted_hid_backend.h): a Shuttle's reports recorded until it is unplugged, written as a
// hid-recorder file that reads back with the descriptor, the reports and their times; stop()
// and the time limit end it; the errors name the device, the udev rule or the file, and a file
// that cannot be written leaves nothing behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <thread>

#include "mimic/hid/device_record.h"
#include "mimic/hid/recording.h"
#include "scripted_hid_backend.h"

namespace mimic::hid {
namespace {

using testing::FakeClock;
using testing::ScriptedBackend;

std::filesystem::path tempDir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hid_device_record_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

struct Rig {
  FakeClock clock;
  std::shared_ptr<ScriptedBackend> backend = std::make_shared<ScriptedBackend>(&clock);
  HidRecording shuttle;
  DeviceInfo info;
  Rig() {
    Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
    EXPECT_TRUE(rec.ok());
    if (rec) shuttle = *rec;
    info.path = "/dev/hidraw5";
    info.identity.vendor = 0x0b33;
    info.identity.product = 0x0020;
    info.manufacturer = "Contour Design";
    info.product = "ShuttleXpress";
    backend->plug(info, shuttle.descriptor);
  }
  RecordOptions options(const std::string& file) {
    RecordOptions o;
    o.device = *parseDeviceSelector("0b33:0020");
    o.out = tempDir() / file;
    o.backend = backend;
    o.clock = clock.function();
    o.pollSeconds = 0.002;
    return o;
  }
};

TEST(HidDeviceRecord, RecordsUntilUnpluggedAndTheFileReadsBack) {
  Rig rig;
  RecordOptions o = rig.options("until_unplugged.hid");
  std::vector<std::string> said;
  std::mutex m;
  o.report = [&](const std::string& s) {
    std::lock_guard lock(m);
    said.push_back(s);
  };
  Expected<RecordSummary> result = Error{"not run"};
  std::thread recorder([&] { result = recordDevice(o); });
  ASSERT_TRUE(rig.backend->waitFor(rig.info.path,
                                   [](const ScriptedBackend::Node& n) { return n.opens == 1; }));
  const double t0 = rig.clock.seconds() + 3.0;  // the file's times start at the first report
  for (const HidEvent& e : rig.shuttle.events) {
    rig.clock.set(t0 + e.microseconds * 1e-6);
    rig.backend->send(rig.info.path, e.bytes);
    ASSERT_TRUE(rig.backend->waitIdle(rig.info.path));
  }
  rig.backend->unplug(rig.info.path);
  recorder.join();
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_TRUE(result->removed);
  EXPECT_EQ(result->events, rig.shuttle.events.size());
  EXPECT_EQ(result->name, "Contour Design ShuttleXpress");
  Expected<HidRecording> back = loadHidRecording(o.out);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->name, "Contour Design ShuttleXpress");
  EXPECT_EQ(back->vendor, 0x0b33);
  EXPECT_EQ(back->product, 0x0020);
  EXPECT_EQ(back->descriptor, rig.shuttle.descriptor);
  ASSERT_EQ(back->events.size(), rig.shuttle.events.size());
  for (size_t i = 0; i < back->events.size(); ++i) {
    EXPECT_EQ(back->events[i].bytes, rig.shuttle.events[i].bytes) << i;
    EXPECT_NEAR(double(back->events[i].microseconds), double(rig.shuttle.events[i].microseconds),
                1.0)
        << i;
  }
  std::lock_guard lock(m);
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.front(), "recording /dev/hidraw5 (Contour Design ShuttleXpress)");
  EXPECT_EQ(said.back(), "removed /dev/hidraw5 (ShuttleXpress)");
}

TEST(HidDeviceRecord, StopAndTheTimeLimitEndIt) {
  Rig rig;
  RecordOptions o = rig.options("stopped.hid");
  std::atomic<bool> stop{false};
  o.stop = [&] { return stop.load(); };
  Expected<RecordSummary> result = Error{"not run"};
  std::thread recorder([&] { result = recordDevice(o); });
  ASSERT_TRUE(rig.backend->waitFor(rig.info.path,
                                   [](const ScriptedBackend::Node& n) { return n.opens == 1; }));
  rig.backend->send(rig.info.path, {0, 1, 0, 0, 0});
  ASSERT_TRUE(rig.backend->waitIdle(rig.info.path));
  stop = true;
  recorder.join();
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_FALSE(result->removed);
  EXPECT_EQ(rig.backend->node(rig.info.path).closes, 1);
  // Whether the report made it in depends on the poll it fell before: at most the one sent.
  EXPECT_LE(result->events, 1u);
  EXPECT_TRUE(loadHidRecording(o.out).ok());

  // Two seconds on the clock: the recorder stops by itself.
  RecordOptions timed = rig.options("timed.hid");
  timed.seconds = 2.0;
  Expected<RecordSummary> r2 = Error{"not run"};
  std::thread second([&] { r2 = recordDevice(timed); });
  ASSERT_TRUE(rig.backend->waitFor(rig.info.path,
                                   [](const ScriptedBackend::Node& n) { return n.opens == 2; }));
  rig.clock.advance(2.5);
  second.join();
  ASSERT_TRUE(r2.ok()) << r2.error().message;
  EXPECT_FALSE(r2->removed);
}

TEST(HidDeviceRecord, ErrorsNameTheDeviceTheRuleOrTheFile) {
  Rig rig;
  for (const char* bad : {"0b33", "0b33:", "zz:0020", "0b33:0020x", "10000:1", "hidraw3"}) {
    Expected<DeviceSelector> s = parseDeviceSelector(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.error().message.find("VID:PID in hex"), std::string::npos);
  }
  ASSERT_TRUE(parseDeviceSelector("/dev/hidraw5").ok());
  RecordOptions byPath = rig.options("x.hid");
  byPath.device = *parseDeviceSelector("/dev/hidraw9");
  Expected<RecordSummary> r = recordDevice(byPath);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "no HID device /dev/hidraw9 (see mimic hid list)");
  RecordOptions other = rig.options("x.hid");
  other.device = *parseDeviceSelector("0b33:0030");
  r = recordDevice(other);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "no HID device 0b33:0030 (see mimic hid list)");
  // No permission: the udev rule, and no open attempted.
  rig.backend->failOpens(rig.info.path, {EACCES});
  r = recordDevice(rig.options("denied.hid"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/dev/hidraw5: Permission denied; install the udev rule"),
            std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("data/udev/70-mimic.rules"), std::string::npos);
  EXPECT_TRUE(rig.backend->node(rig.info.path).openAttempts.empty());
  EXPECT_FALSE(std::filesystem::exists(tempDir() / "denied.hid"));
  rig.backend->failOpens(rig.info.path, {});
  // An output folder that does not exist: an Error naming the file, nothing written.
  RecordOptions nowhere = rig.options("missing/dir/out.hid");
  nowhere.stop = [] { return true; };
  r = recordDevice(nowhere);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("out.hid"), std::string::npos) << r.error().message;
  EXPECT_FALSE(std::filesystem::exists(tempDir() / "missing"));
  RecordOptions invalid = rig.options("x.hid");
  invalid.pollSeconds = 0.0;
  EXPECT_FALSE(recordDevice(invalid).ok());
  std::filesystem::remove_all(tempDir());
}

}  // namespace
}  // namespace mimic::hid
