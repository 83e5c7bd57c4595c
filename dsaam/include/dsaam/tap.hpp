// SPDX-License-Identifier: MIT
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "dsaam/message.hpp"

namespace dsaam {

/// What a passive tap receives: the flow's name and the message (payload shared, never
/// copied).
using TapCallback = std::function<void(const std::string& flow, const Message& m)>;

/// A passive observer of flows (the recorder, the rviz bridge: docs/architecture.md).
/// Sources hand it each message they emit on a tapped flow; it calls its callback on its
/// own thread, in each flow's emission order. It takes no part in time management: its queue is
/// unbounded, so it never blocks a source, and what it does cannot change the simulation.
/// The order between two flows is the order of emission in real time (not deterministic
/// across threads); sort by (timestamp, flow) if you need one.
class Tap {
 public:
  explicit Tap(TapCallback callback);
  ~Tap();
  Tap(const Tap&) = delete;
  Tap& operator=(const Tap&) = delete;

  /// Called by a source, from its thread. Never blocks on the consumer.
  void push(const std::string* flow, const Message& m);
  /// Delivers what is queued, then stops the thread. Rethrows the callback's exception.
  void finish();
  std::size_t delivered() const;

 private:
  void loop();
  TapCallback callback_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::pair<const std::string*, Message>> queue_;
  bool done_ = false;
  std::size_t delivered_ = 0;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace dsaam
