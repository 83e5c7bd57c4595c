// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <vector>

namespace dsaam::lcm {

/// Fractions of outgoing datagrams to mistreat, for testing the transport's reliability.
struct FaultOptions {
  double drop = 0;        ///< [0, 1] never sent
  double duplicate = 0;   ///< [0, 1] sent twice
  double reorder = 0;     ///< [0, 1] held back and sent after the next datagram
  double delay = 0;       ///< [0, 1] held back for delay_ms
  double delay_ms = 2.0;  ///< [ms]
  std::uint64_t seed = 1;
  bool any() const { return drop > 0 || duplicate > 0 || reorder > 0 || delay > 0; }
};

/// Sits between the transport and LCM's publish. Seeded; thread-safe. The faults it
/// makes are not reproducible across runs (they depend on thread timing), which is the
/// point: the simulation's results must not depend on them.
class FaultInjector {
 public:
  using Publish = std::function<void(const std::string& channel, const std::vector<std::uint8_t>&)>;
  /// @throws std::invalid_argument if a fraction is outside [0, 1].
  FaultInjector(FaultOptions options, Publish publish);

  void send(const std::string& channel, const std::vector<std::uint8_t>& data);
  /// Sends held datagrams whose time has come (call it every millisecond or so).
  void flush_due();

  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t duplicated() const { return duplicated_; }
  std::uint64_t reordered() const { return reordered_; }
  std::uint64_t delayed() const { return delayed_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Held {
    std::string channel;
    std::vector<std::uint8_t> data;
    Clock::time_point due;
    bool until_next;  // reorder: released by the next send
  };
  FaultOptions o_;
  Publish publish_;
  std::mutex mu_;
  std::mt19937_64 rng_;
  std::vector<Held> held_;
  std::uint64_t dropped_ = 0, duplicated_ = 0, reordered_ = 0, delayed_ = 0;
};

}  // namespace dsaam::lcm
