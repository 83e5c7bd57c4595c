// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/peer_runtime.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::ros1 {

/// A node's phase, as its presence says (the value on the wire).
using Phase = PeerPhase;

/// When a sink acknowledges what it consumed.
enum class AckPolicy {
  /// After every consumption, as the thesis' ROS implementation (2.5).
  kEveryMessage,
  /// When the source may be blocked on it, or half the buffer is free again (the DDS
  /// transport's credit rule): fewer acks, the same bound.
  kHalfBuffer,
};

/// Where and how a ROS 1 node talks.
struct RosOptions {
  /// ROS master URI, e.g. "http://127.0.0.1:11311"; empty: ROS_MASTER_URI (roscpp's rule).
  std::string master_uri;
  /// ROS namespace of the run's nodes and topics, [A-Za-z][A-Za-z0-9_]*: one per run
  /// among the runs alive at the same time on one master.
  std::string ns = "dsaam";
  AckPolicy acks = AckPolicy::kEveryMessage;
  PeerOptions peer;  ///< start, liveness, pacing and identity of the run
};

/// Counters of one process' transport, for reports and tests.
struct RosStats {
  std::uint64_t data_sent = 0;      ///< envelopes published
  std::uint64_t acks_sent = 0;      ///< Ack messages published
  std::uint64_t acks_received = 0;  ///< Ack messages received
  std::uint64_t rejected = 0;       ///< messages refused (other topology, stranger, ...)
  std::uint64_t max_buffered = 0;   ///< [messages] largest sink buffer seen (<= queue)
};

/// A ROS graph name component for `name`: letters and digits kept, every other byte
/// written as `_XX` (hex), so distinct names give distinct, valid names.
std::string ros_name(const std::string& name);

/// DSAAM over ROS 1 (roscpp), for one node per process (the peer runtime over TCPROS).
///
/// Flows. Each flow is a topic `/<ns>/flow_<ros_name(flow)>` of dsaam_ros1/Envelope (t,
/// next, seq, source id, topology id, and the payload as the flow codec's bytes), over
/// TCPROS with TCP_NODELAY; the process is the ROS node `/<ns>/node_<ros_name(node)>`.
///
/// Backpressure (thesis 2.5: ROS sends asynchronously, so the source learns the room left
/// in a sink's buffer from acknowledgements). Each sink publishes dsaam_ros1/Ack (its
/// cumulative count of consumed messages: a credit) on `/<ns>/ack_<ros_name(flow)>`, to
/// which the source subscribes; the peer runtime's window keeps at most queue_s messages
/// per sink emitted and not consumed, wherever they are (roscpp's outgoing queue, the
/// socket, roscpp's incoming queue, the sink's buffer). Roscpp's own queues are unbounded
/// (size 0), so it never drops a message; the acks bound them. A source counts a message
/// delivered once its sinks acknowledged it, so each sink acknowledges what it consumed
/// last when it finishes.
///
/// Start. A node is matched once every peer that subscribes to one of its topics (the sinks
/// of its flows, the source of each flow it acks, every peer's presence, on
/// `/<ns>/presence`) is connected, as roscpp's subscriber-connect callbacks name them.
///
/// roscpp is a per-process singleton: one RosTransport per process.
class RosTransport final : public PeerTransport {
 public:
  /// Initialises roscpp as node `/<ns>/node_<ros_name(node)>` and checks the master.
  /// @throws std::invalid_argument on a bad namespace or timeout, std::runtime_error if
  ///         no ROS master answers at the URI (naming it) or roscpp is already initialised.
  RosTransport(std::string node, RosOptions options = {});
  ~RosTransport() override;

  RosStats stats() const;
  std::vector<Counter> counters() const override;
  std::vector<Counter> process_counters() const override;
  /// The master this process talks to.
  const std::string& master_uri() const { return master_uri_; }

  // Internal state (implementation detail).
  struct Ros;

 private:
  void open_channels(const Topology& topology) override;
  void announce(PeerPhase phase, Time t, const std::string& reason) override;
  void send(PeerOutput& out, const Message& m) override;
  void send_credit(PeerInput& in) override;
  void poll(Clock::duration timeout, const std::function<bool()>& done) override;
  bool matched(std::string* missing) override;
  std::string unmatched_error(const std::string& missing, const std::string& within) const override;
  void refresh(PeerOutput& out) override;
  void refresh(PeerInput& in) override;
  void check_medium() override;
  std::string where() const;

  RosOptions opt_;
  std::string master_uri_;
  std::unique_ptr<Ros> ros_;
  std::atomic<std::uint64_t> acks_sent_{0}, acks_received_{0};
};

/// Registers "ros1" in `registry`: its command-line options and its node transports.
void register_transport(TransportRegistry& registry);

}  // namespace dsaam::ros1
