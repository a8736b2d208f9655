#pragma once
// SpscQueue: a bounded lock-free ring for exactly one producer thread (a device's I/O thread)
// and one consumer thread (the UI loop). push() never blocks: when the ring is full it
// returns false and the caller counts a dropped report (a UI that stalls must not stall the
// device reader). Capacity is rounded up to a power of two; one slot stays empty.
#include <atomic>
#include <cassert>
#include <cstddef>
#include <memory>
#include <new>
#include <utility>

namespace mimic::hid {

template <class T>
class SpscQueue {
 public:
  explicit SpscQueue(size_t capacity) {
    size_t n = 2;
    while (n < capacity + 1) n <<= 1;
    mask_ = n - 1;
    slots_ = std::make_unique<T[]>(n);
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer only.
  bool push(T value) {
    const size_t head = head_.load(std::memory_order_relaxed);
    const size_t next = (head + 1) & mask_;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = std::move(value);
    head_.store(next, std::memory_order_release);
    return true;
  }
  // Consumer only.
  bool pop(T& out) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = std::move(slots_[tail]);
    tail_.store((tail + 1) & mask_, std::memory_order_release);
    return true;
  }
  size_t capacity() const { return mask_; }

 private:
  // Head and tail on their own cache lines: the two threads write one each.
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
  size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
};

}  // namespace mimic::hid
