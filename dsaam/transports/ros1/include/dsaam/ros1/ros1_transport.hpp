// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/node.hpp"
#include "dsaam/transport.hpp"

namespace dsaam::ros1 {

/// A node's phase, as its presence says (same phases as the DDS transport's).
enum class Phase : std::uint8_t {
  kWaiting = 0,  ///< its topics are advertised; waiting for its peers to connect
  kMatched = 1,  ///< every peer that should subscribe to one of its topics has
  kRunning = 2,  ///< running
  kDone = 3,     ///< every event before the stop time done, everything sent consumed
  kAborted = 4,  ///< stopped on an error (the presence says why)
};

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
  double start_timeout_s = 10.0;  ///< [s] wait for every peer at start
  double peer_timeout_s = 5.0;    ///< [s] a running peer silent this long has died
  double hello_period_s = 0.05;   ///< [s] presence period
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

/// DSAAM over ROS 1 (roscpp), for one node per process (same shape as dds::DdsTransport).
///
/// Flows. Each flow is a topic `/<ns>/flow_<ros_name(flow)>` of dsaam_ros1/Envelope (t,
/// next, seq, source id, topology id, and the payload as the flow codec's bytes), over
/// TCPROS with TCP_NODELAY; the process is the ROS node `/<ns>/node_<ros_name(node)>`.
///
/// Backpressure (thesis 2.5: ROS sends asynchronously, so the source learns the room left
/// in a sink's buffer from acknowledgements). Each sink publishes dsaam_ros1/Ack (its
/// cumulative count of consumed messages) on `/<ns>/ack_<ros_name(flow)>`, to which the
/// source subscribes. A source emits message #k only if k < consumed_s + queue_s for every
/// sink s: the in-process rule (sent - consumed <= queue), so at most queue_s messages per
/// sink are emitted and not consumed, wherever they are (roscpp's outgoing queue, the
/// socket, roscpp's incoming queue, the sink's buffer). Roscpp's own queues are unbounded
/// (size 0), so it never drops a message; the acks bound them.
///
/// Start, stop, liveness. Every node publishes dsaam_ros1/Presence on `/<ns>/presence`
/// every hello_period_s. A node says kMatched once every peer that subscribes to one of
/// its topics (the sinks of its flows, the source of each flow it acks, every peer's
/// presence) is connected, as roscpp's subscriber-connect callbacks name them; it starts
/// once every peer has said so too: no message is published before the link that carries
/// it exists. A peer missing after start_timeout_s is named; a running peer silent for
/// peer_timeout_s has died; a peer that aborted stops this node with its reason.
///
/// roscpp is a per-process singleton: one RosTransport per process.
class RosTransport final : public Transport {
 public:
  /// Initialises roscpp as node `/<ns>/node_<ros_name(node)>` and checks the master.
  /// @throws std::invalid_argument on a bad namespace or timeout, std::runtime_error if
  ///         no ROS master answers at the URI (naming it) or roscpp is already initialised.
  RosTransport(std::string node, RosOptions options = {});
  ~RosTransport() override;
  RosTransport(const RosTransport&) = delete;
  RosTransport& operator=(const RosTransport&) = delete;

  /// Advertises and subscribes the topics of this node's flows, and starts saying presence.
  /// @pre `topology` outlives the transport.
  void connect(const Topology& topology) override;
  std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) override;
  std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                        Signal& signal) override;

  /// Runs `node` (attached to this transport) to the end: start barrier, run, then stay
  /// until every sink has consumed everything and every source has finished.
  /// @throws std::runtime_error on a missing or dead peer, ContractError, NodeError.
  void run(Node& node);

  const RosStats& stats() const { return stats_; }
  /// The master this process talks to.
  const std::string& master_uri() const { return master_uri_; }

  // Internal state (implementation detail).
  struct Ros;
  struct OutFlow;
  struct InFlow;

 private:
  friend class RosOutputPort;
  friend class RosInputPort;
  using Clock = std::chrono::steady_clock;
  struct Peer {
    bool seen = false;
    Phase phase = Phase::kWaiting;
    Clock::time_point last_heard;
  };

  void presence_loop();
  void publish_presence(Phase phase, const std::string& reason = {});
  void send_ack(InFlow& in);
  /// Runs the roscpp callbacks that are ready (data, acks, presence, connections), waiting
  /// up to `timeout` for the first.
  void service(std::chrono::microseconds timeout = std::chrono::microseconds(0));
  bool matched(std::string* missing) const;
  void check_peers(Clock::time_point now);
  void fail(const std::string& what);
  void check();
  bool delivered_all() const;
  bool sources_done();
  std::string where() const;

  std::string node_;
  RosOptions opt_;
  std::string master_uri_;
  std::uint64_t node_id_ = 0;
  std::uint64_t topology_ = 0;
  std::unique_ptr<Ros> ros_;
  std::map<std::string, std::unique_ptr<OutFlow>> outs_;
  std::map<std::string, std::unique_ptr<InFlow>> ins_;
  std::vector<std::string> source_peers_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, int> reject_logged_;
  std::string error_;
  RosStats stats_;
  // The node thread runs every roscpp callback; the presence thread only publishes.
  std::atomic<Phase> phase_{Phase::kWaiting};
  std::atomic<Time> time_{0};
  std::mutex presence_mu_;  // with presence_cv_: stops presence_loop
  std::condition_variable presence_cv_;
  bool stop_ = false;
  std::thread presence_thread_;
};

}  // namespace dsaam::ros1
