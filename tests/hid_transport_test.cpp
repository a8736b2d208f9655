// The HID transport (device_manager.h, spsc_queue.h): the lock-free queue under two threads,
// sysfs descriptor paths, permission advice, enumeration and a manager that starts and stops
// cleanly. With /dev/uhid (root, the uhid module), a virtual ShuttleXpress goes through the
// real hidraw enumerate / open / read / removal path; elsewhere that test is skipped.
#include <fcntl.h>
#include <linux/input.h>
#include <linux/uhid.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "mimic/hid/device_manager.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/spsc_queue.h"

namespace mimic::hid {
namespace {

TEST(HidTransport, SpscQueueFillsDrainsAndKeepsOrderAcrossThreads) {
  SpscQueue<int> q(5);
  EXPECT_EQ(q.capacity(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));  // full: refused, not blocked
  int v = -1;
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.pop(v));

  SpscQueue<std::vector<uint8_t>> big(64);
  constexpr int kCount = 200000;
  std::thread producer([&] {
    for (int i = 0; i < kCount;) {
      std::vector<uint8_t> r = {uint8_t(i), uint8_t(i >> 8), uint8_t(i >> 16)};
      if (big.push(std::move(r)))
        ++i;
      else
        std::this_thread::yield();
    }
  });
  int next = 0;
  std::vector<uint8_t> r;
  while (next < kCount) {
    if (!big.pop(r)) {
      std::this_thread::yield();
      continue;
    }
    ASSERT_EQ(r.size(), 3u);
    ASSERT_EQ(r[0] | (r[1] << 8) | (r[2] << 16), next);
    ++next;
  }
  producer.join();
}

TEST(HidTransport, SysfsDescriptorPaths) {
  EXPECT_EQ(sysfsDescriptorPath("/dev/hidraw3")->string(),
            "/sys/class/hidraw/hidraw3/device/report_descriptor");
  for (const char* bad : {"/dev/hidraw", "/dev/sda", "/dev/hidraw1x", "hidrawX"})
    EXPECT_FALSE(sysfsDescriptorPath(bad).ok()) << bad;
  Expected<std::vector<uint8_t>> d = readReportDescriptor("/dev/hidraw9999");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("/dev/hidraw9999: report descriptor"), std::string::npos)
      << d.error().message;
}

TEST(HidTransport, PermissionErrorsNameTheUdevRule) {
  EXPECT_NE(openErrorAdvice(EACCES, "/dev/hidraw2").find("data/udev/70-mimic.rules"),
            std::string::npos);
  EXPECT_NE(openErrorAdvice(EACCES, "/dev/hidraw2").find("/dev/hidraw2: Permission denied"),
            std::string::npos);
  EXPECT_NE(openErrorAdvice(EBUSY, "/dev/hidraw2").find("another program"), std::string::npos);
  EXPECT_EQ(openErrorAdvice(ENODEV, "/dev/hidraw2").find("udev"), std::string::npos);
}

TEST(HidTransport, EnumerationAndAnIdleManager) {
  for (const DeviceInfo& d : enumerateDevices(true)) {
    EXPECT_FALSE(d.path.empty());
    EXPECT_EQ(d.canOpen, d.whyNot.empty()) << d.path;
  }
  DeviceManager::Options options;
  options.filter = [](const DeviceInfo&) { return false; };  // open nothing real here
  Expected<std::unique_ptr<DeviceManager>> m = DeviceManager::create(options);
  ASSERT_TRUE(m.ok()) << m.error().message;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE((*m)->poll(1 / 60.0).devices.empty());
  EXPECT_TRUE((*m)->openDevices().empty());
  m->reset();  // joins the hotplug thread: must not hang
}

// A virtual device through /dev/uhid: the kernel creates a real hidraw node for it.
class Uhid {
 public:
  Uhid() : fd_(::open("/dev/uhid", O_RDWR | O_CLOEXEC)) { err_ = errno; }
  ~Uhid() {
    if (fd_ >= 0) {
      destroy();
      ::close(fd_);
    }
  }
  bool ok() const { return fd_ >= 0; }
  int error() const { return err_; }
  bool create(const std::vector<uint8_t>& desc, uint16_t vendor, uint16_t product) {
    uhid_event ev{};
    ev.type = UHID_CREATE2;
    std::snprintf(reinterpret_cast<char*>(ev.u.create2.name), sizeof ev.u.create2.name,
                  "mimic uhid test");
    std::memcpy(ev.u.create2.rd_data, desc.data(), desc.size());
    ev.u.create2.rd_size = uint16_t(desc.size());
    ev.u.create2.bus = BUS_USB;
    ev.u.create2.vendor = vendor;
    ev.u.create2.product = product;
    return ::write(fd_, &ev, sizeof ev) == ssize_t(sizeof ev);
  }
  bool input(const std::vector<uint8_t>& report) {
    uhid_event ev{};
    ev.type = UHID_INPUT2;
    ev.u.input2.size = uint16_t(report.size());
    std::memcpy(ev.u.input2.data, report.data(), report.size());
    return ::write(fd_, &ev, sizeof ev) == ssize_t(sizeof ev);
  }
  void destroy() {
    uhid_event ev{};
    ev.type = UHID_DESTROY;
    (void)!::write(fd_, &ev, sizeof ev);
  }

 private:
  int fd_;
  int err_ = 0;
};

TEST(HidTransport, VirtualShuttleThroughHidrawWithUhid) {
  Uhid uhid;
  if (!uhid.ok())
    GTEST_SKIP() << "/dev/uhid unavailable (" << std::strerror(uhid.error())
                 << "): the real hidraw enumerate/open/read/removal path is not exercised here";
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(uhid.create(rec->descriptor, 0x0b33, 0x0020));
  DeviceManager::Options options;
  options.profileFolders = {MIMIC_SOURCE_DIR "/data/devices"};
  options.filter = [](const DeviceInfo& d) {
    return d.identity.vendor == 0x0b33 && d.identity.product == 0x0020;
  };
  options.rescanSeconds = 0.1;
  options.useHotplug = false;  // a uhid device makes no USB hotplug event
  Expected<std::unique_ptr<DeviceManager>> m = DeviceManager::create(options);
  ASSERT_TRUE(m.ok());
  auto pollUntil = [&](auto&& done) {
    for (int i = 0; i < 300; ++i) {
      ManagerFrame f = (*m)->poll(1 / 60.0);
      if (done(f)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  ASSERT_TRUE(pollUntil([&](const ManagerFrame&) { return !(*m)->openDevices().empty(); }));
  // Jog counter 10 -> 11 -> 12: after the reference, +2 detents in total.
  double moved = 0.0;
  ASSERT_TRUE(uhid.input({0, 10, 0, 0, 0}));
  ASSERT_TRUE(uhid.input({0, 11, 0, 0, 0}));
  ASSERT_TRUE(uhid.input({0, 12, 0, 0, 0}));
  ASSERT_TRUE(pollUntil([&](const ManagerFrame& f) {
    for (const DeviceFrame& d : f.devices)
      for (const ControlEvent& e : d.events)
        if (e.kind == ControlKind::Relative) moved += e.value;
    return moved >= 2.0;
  }));
  EXPECT_DOUBLE_EQ(moved, 2.0);
  uhid.destroy();
  bool removed = false;
  ASSERT_TRUE(pollUntil([&](const ManagerFrame& f) {
    for (const std::string& msg : f.messages)
      if (msg.rfind("removed ", 0) == 0) removed = true;
    return removed;
  }));
  EXPECT_TRUE((*m)->openDevices().empty());
}

}  // namespace
}  // namespace mimic::hid
