// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

namespace dsaam {

/// Bounded lock-free single-producer single-consumer FIFO of at most `capacity` elements
/// (a DSAAM sink buffer, thesis 2.4.2.1 "B is a queue of size n"). The producer and the
/// consumer each own one index and keep a cached copy of the other's, so the hot path
/// touches the shared line only when the cached view says full/empty.
template <class T>
class SpscQueue {
 public:
  explicit SpscQueue(std::size_t capacity) : capacity_(capacity), slots_(capacity + 1) {}
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const { return capacity_; }

  // ---- producer side
  bool full() {
    const std::size_t next = inc(tail_.load(std::memory_order_relaxed));
    if (next != head_cache_) return false;
    head_cache_ = head_.load(std::memory_order_acquire);
    return next == head_cache_;
  }
  /// Pushes a copy of `v`; returns false (and does nothing) when full.
  bool try_push(const T& v) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = inc(tail);
    if (next == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    slots_[tail] = v;
    tail_.store(next, std::memory_order_release);
    return true;
  }

  // ---- consumer side
  /// The oldest element, or nullptr when empty. Valid until pop().
  T* front() {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return nullptr;
    }
    return &slots_[head];
  }
  /// Removes the oldest element. @pre front() != nullptr.
  void pop() {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    slots_[head] = T{};  // release what the element holds (e.g. a shared payload) now
    head_.store(inc(head), std::memory_order_release);
  }

 private:
  std::size_t inc(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }

  const std::size_t capacity_;
  std::vector<T> slots_;  // one slot more than capacity tells full from empty
  alignas(64) std::atomic<std::size_t> head_{0};  // consumer's
  std::size_t tail_cache_ = 0;                    // consumer's view of tail_
  alignas(64) std::atomic<std::size_t> tail_{0};  // producer's
  std::size_t head_cache_ = 0;                    // producer's view of head_
};

}  // namespace dsaam
