// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "dsaam/message.hpp"
#include "dsaam/signal.hpp"
#include "dsaam/topology.hpp"

namespace dsaam {

/// The source end of one flow in one node. The node calls try_send() with the same
/// message until it returns true; the port delivers it to every sink exactly once and
/// never has more undelivered-or-unconsumed messages for a sink than its buffer holds
/// (backpressure). A port never blocks: it returns false and notifies the node's signal
/// when sending may make progress again.
class OutputPort {
 public:
  virtual ~OutputPort() = default;
  /// @return true once every sink has `m`.
  virtual bool try_send(const Message& m) = 0;
  /// True if a try_send() now would make progress (some pending sink has room).
  virtual bool writable() = 0;
  /// Event flows: the smallest time a sink currently asks to be granted (InputPort::request)
  /// that is after `granted`, or kTimeMax if none. A message on an event flow is a grant
  /// when its payload is null: "no message before its t". Transports without event flows
  /// keep this default (no requests).
  virtual Time pending_request(Time /*granted*/) { return kTimeMax; }
  /// Event flows: a count that changes with every request a sink makes (a value changed
  /// and changed back still changes it), so that the source knows when to look again.
  virtual std::uint64_t request_epoch() { return 0; }
};

/// The sink end of one flow in one node: its buffer, in timestamp order.
class InputPort {
 public:
  virtual ~InputPort() = default;
  /// The oldest unconsumed message, or nullptr if none has arrived.
  virtual const Message* front() = 0;
  /// Consumes the front message and tells the source that buffer space is free.
  /// @pre front() != nullptr
  virtual void pop() = 0;
  /// Event flows: asks the source for a message or a grant of "no message before `t`"; a
  /// later request replaces an earlier one. The source's signal is notified.
  /// @throws std::logic_error if the transport does not carry event flows.
  virtual void request(Time t);
};

/// Connects nodes' ports. In-process, LCM, ROS 1 and DDS implement it. A transport is
/// handed the validated topology, then one open_* call per port of the nodes it hosts;
/// `signal` is the owning node's: the transport notifies it when a port it returned may
/// have become readable or writable.
class Transport {
 public:
  virtual ~Transport() = default;
  virtual void connect(const Topology& topology) = 0;
  virtual std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) = 0;
  virtual std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                                Signal& signal) = 0;
};

}  // namespace dsaam
