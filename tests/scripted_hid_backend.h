#pragma once
// A HidBackend (hid_backend.h) that plays the kernel's part, for tests of the DeviceManager's
// logic: device nodes plugged and unplugged by the test, input reports queued on a node and
// handed to the I/O thread's blocking read() in order, opens that fail with a scripted errno,
// and a hotplug watch the test fires. A read blocks (for real, up to its timeout) until a
// report comes or the node goes; a node that goes makes the read in progress return -1, like
// hidraw's ENODEV. A fake clock stands in for steady_clock, so retries and rescans are checked
// without sleeping.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mimic/hid/hid_backend.h"

namespace mimic::hid::testing {

class FakeClock {
 public:
  std::chrono::steady_clock::time_point now() const {
    return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns_.load()));
  }
  void set(double seconds) { ns_ = int64_t(seconds * 1e9 + 0.5); }
  void advance(double seconds) { ns_ += int64_t(seconds * 1e9 + 0.5); }
  double seconds() const { return double(ns_.load()) * 1e-9; }
  std::function<std::chrono::steady_clock::time_point()> function() {
    return [this] { return now(); };
  }

 private:
  std::atomic<int64_t> ns_{1'000'000'000};  // 1 s: not the epoch, which is nobody's "now"
};

class ScriptedBackend : public HidBackend {
 public:
  struct Node {
    DeviceInfo info;
    std::vector<uint8_t> descriptor;
    bool present = false;
    uint64_t generation = 0;  // bumped by each unplug: a handle of an old arrival stays dead
    std::deque<std::vector<uint8_t>> pending;
    std::deque<int> openErrors;        // errno of the next opens; empty: they succeed
    std::vector<double> openAttempts;  // clock seconds of each open()
    int opens = 0, closes = 0, descriptorReads = 0, failedReads = 0;
    int readersWaiting = 0;  // I/O threads blocked in read() with nothing pending
    uint64_t delivered = 0;
  };

  explicit ScriptedBackend(const FakeClock* clock = nullptr) : clock_(clock) {}

  void plug(const DeviceInfo& info, const std::vector<uint8_t>& descriptor) {
    {
      std::lock_guard lock(m_);
      Node& n = nodes_[info.path];
      n.info = info;
      n.descriptor = descriptor;
      n.present = true;
      n.pending.clear();
    }
    fire();
  }
  void unplug(const std::string& path) {
    {
      std::lock_guard lock(m_);
      Node& n = nodes_.at(path);
      n.present = false;
      ++n.generation;
      n.pending.clear();
    }
    cv_.notify_all();
    fire();
  }
  // A hotplug event with nothing changed (libusb reports every USB device, not only HID ones).
  void fire() {
    std::function<void()> f;
    {
      std::lock_guard lock(m_);
      f = changed_;
    }
    if (f) f();
  }
  void send(const std::string& path, std::vector<uint8_t> report) {
    {
      std::lock_guard lock(m_);
      nodes_.at(path).pending.push_back(std::move(report));
    }
    cv_.notify_all();
  }
  void failOpens(const std::string& path, std::deque<int> errors) {
    std::lock_guard lock(m_);
    nodes_.at(path).openErrors = std::move(errors);
  }
  // A copy of the node's state.
  Node node(const std::string& path) const {
    std::lock_guard lock(m_);
    return nodes_.at(path);
  }
  // Waits (up to `seconds` of real time) until `done(node)` holds; false on timeout.
  bool waitFor(const std::string& path, const std::function<bool(const Node&)>& done,
               double seconds = 5.0) {
    std::unique_lock lock(m_);
    return cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                        [&] { return done(nodes_.at(path)); });
  }
  // Every report sent has been read and the I/O thread is back in read(): all of them are in
  // the manager's queue (or counted as dropped).
  bool waitIdle(const std::string& path) {
    return waitFor(path, [](const Node& n) { return n.pending.empty() && n.readersWaiting > 0; });
  }
  bool watching() const {
    std::lock_guard lock(m_);
    return bool(changed_);
  }

  std::vector<DeviceInfo> enumerate() override {
    std::lock_guard lock(m_);
    std::vector<DeviceInfo> out;
    for (const auto& [path, n] : nodes_)
      if (n.present) out.push_back(n.info);
    return out;
  }
  std::optional<int> probe(const std::string& path) override {
    std::lock_guard lock(m_);
    auto it = nodes_.find(path);
    if (it == nodes_.end() || !it->second.present) return ENOENT;
    if (!it->second.openErrors.empty()) return it->second.openErrors.front();
    return std::nullopt;
  }
  Expected<std::vector<uint8_t>> reportDescriptor(const std::string& path) override {
    std::lock_guard lock(m_);
    auto it = nodes_.find(path);
    if (it == nodes_.end() || !it->second.present)
      return Error{path + ": report descriptor: no such device"};
    ++it->second.descriptorReads;
    return it->second.descriptor;
  }
  HidOpenResult open(const std::string& path) override {
    std::lock_guard lock(m_);
    auto it = nodes_.find(path);
    if (it == nodes_.end() || !it->second.present) return {nullptr, ENOENT};
    Node& n = it->second;
    n.openAttempts.push_back(clock_ ? clock_->seconds() : 0.0);
    if (!n.openErrors.empty()) {
      const int err = n.openErrors.front();
      n.openErrors.pop_front();
      return {nullptr, err};
    }
    ++n.opens;
    return {std::make_unique<Handle>(this, path, n.generation), 0};
  }
  std::unique_ptr<HotplugWatch> watch(std::function<void()> changed) override {
    std::lock_guard lock(m_);
    if (!hotplug) return nullptr;
    changed_ = std::move(changed);
    return std::make_unique<Watch>(this);
  }

  bool hotplug = true;  // false: like a libusb without LIBUSB_CAP_HAS_HOTPLUG

 private:
  class Handle final : public HidHandle {
   public:
    Handle(ScriptedBackend* b, std::string path, uint64_t generation)
        : b_(b), path_(std::move(path)), generation_(generation) {}
    ~Handle() override {
      {
        std::lock_guard lock(b_->m_);
        ++b_->nodes_.at(path_).closes;
      }
      b_->cv_.notify_all();
    }
    int read(std::span<uint8_t> buffer, int timeoutMs) override {
      std::unique_lock lock(b_->m_);
      Node& n = b_->nodes_.at(path_);
      auto gone = [&] { return !n.present || n.generation != generation_; };
      if (n.pending.empty() && !gone()) {
        ++n.readersWaiting;
        b_->cv_.notify_all();
        b_->cv_.wait_for(lock, std::chrono::milliseconds(timeoutMs),
                         [&] { return !n.pending.empty() || gone(); });
        --n.readersWaiting;
      }
      if (gone()) {
        ++n.failedReads;
        b_->cv_.notify_all();
        return -1;
      }
      if (n.pending.empty()) return 0;
      std::vector<uint8_t> r = std::move(n.pending.front());
      n.pending.pop_front();
      ++n.delivered;
      const size_t len = std::min(r.size(), buffer.size());
      std::memcpy(buffer.data(), r.data(), len);
      b_->cv_.notify_all();
      return int(len);
    }

   private:
    ScriptedBackend* b_;
    std::string path_;
    uint64_t generation_;
  };
  class Watch final : public HotplugWatch {
   public:
    explicit Watch(ScriptedBackend* b) : b_(b) {}
    ~Watch() override {
      std::lock_guard lock(b_->m_);
      b_->changed_ = nullptr;
    }

   private:
    ScriptedBackend* b_;
  };

  const FakeClock* clock_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::map<std::string, Node> nodes_;
  std::function<void()> changed_;
};

}  // namespace mimic::hid::testing
