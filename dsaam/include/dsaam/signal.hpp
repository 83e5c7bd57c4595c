// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace dsaam {

/// An event count: lets a node's thread sleep until a peer changes something it waits on
/// (a message arrived, buffer space was freed, the run was aborted), without a lock on
/// the message path. Waiter: `e = prepare_wait()`, re-check the condition, then
/// `commit_wait(e)` (or `cancel_wait()` if the condition now holds). Notifier: make the
/// condition true, then `notify()`. The seq_cst fence pair (Dekker) guarantees that either
/// the waiter sees the new condition or the notifier sees the waiter; notify() costs one
/// fence and a load when nobody sleeps. Sleeping is a Linux futex.
class Signal {
 public:
  std::uint32_t prepare_wait() {
    waiters_.fetch_add(1, std::memory_order_seq_cst);
    return epoch_.load(std::memory_order_seq_cst);
  }
  void cancel_wait() { waiters_.fetch_sub(1, std::memory_order_relaxed); }
  /// Sleeps until notify() is called after prepare_wait() returned `epoch`.
  void commit_wait(std::uint32_t epoch);
  /// As commit_wait(), but returns after `timeout` at the latest.
  void commit_wait_for(std::uint32_t epoch, std::chrono::nanoseconds timeout);
  void notify() {
#if defined(__SANITIZE_THREAD__)
    // ThreadSanitizer does not model fences: a seq_cst read-modify-write orders the same.
    if (waiters_.fetch_add(0, std::memory_order_seq_cst) != 0) wake();
#else
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (waiters_.load(std::memory_order_relaxed) != 0) wake();
#endif
  }

 private:
  void wake();
  alignas(64) std::atomic<std::uint32_t> epoch_{0};
  std::atomic<std::uint32_t> waiters_{0};
};

/// The CPU's spin-wait hint.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace dsaam
