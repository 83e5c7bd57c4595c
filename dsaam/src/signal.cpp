// SPDX-License-Identifier: MIT
#include "dsaam/signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace dsaam {
namespace {
long futex(std::atomic<std::uint32_t>* addr, int op, std::uint32_t val,
           const timespec* timeout = nullptr) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(addr), op, val, timeout, nullptr, 0);
}
}  // namespace

void Signal::commit_wait(std::uint32_t epoch) {
  // A spurious return is harmless: the caller re-checks its condition.
  futex(&epoch_, FUTEX_WAIT_PRIVATE, epoch);
  waiters_.fetch_sub(1, std::memory_order_relaxed);
}

void Signal::commit_wait_for(std::uint32_t epoch, std::chrono::nanoseconds timeout) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(timeout.count() / 1000000000);
  ts.tv_nsec = static_cast<long>(timeout.count() % 1000000000);
  futex(&epoch_, FUTEX_WAIT_PRIVATE, epoch, &ts);  // relative timeout
  waiters_.fetch_sub(1, std::memory_order_relaxed);
}

void Signal::wake() {
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  futex(&epoch_, FUTEX_WAKE_PRIVATE, INT_MAX);
}

}  // namespace dsaam
