// SPDX-License-Identifier: MIT
#include "dsaam/signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>

namespace dsaam {
namespace {
long futex(std::atomic<std::uint32_t>* addr, int op, std::uint32_t val) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(addr), op, val, nullptr, nullptr, 0);
}
}  // namespace

void Signal::commit_wait(std::uint32_t epoch) {
  // A spurious return is harmless: the caller re-checks its condition.
  futex(&epoch_, FUTEX_WAIT_PRIVATE, epoch);
  waiters_.fetch_sub(1, std::memory_order_relaxed);
}

void Signal::wake() {
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  futex(&epoch_, FUTEX_WAKE_PRIVATE, INT_MAX);
}

}  // namespace dsaam
