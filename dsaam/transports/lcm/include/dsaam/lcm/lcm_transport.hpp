// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/lcm/fault_injector.hpp"
#include "dsaam/lcm/udpm_receiver.hpp"
#include "dsaam/node.hpp"
#include "dsaam/transport.hpp"

namespace dsaam::lcm {

/// The LCM URL every DSAAM process uses unless told otherwise: multicast that never
/// leaves this host (ttl=0). For several hosts, use ttl=1 on a network that routes
/// 239.255.0.0/16 between them (README, "Multi-host").
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

struct LcmOptions {
  std::string url = kDefaultUrl;
  double start_timeout_s = 10.0;  ///< [s] wait for every peer at start
  double peer_timeout_s = 5.0;    ///< [s] a running peer silent this long has died
  double hello_period_s = 0.05;   ///< [s] presence broadcast period
  double nack_delay_s = 0.003;    ///< [s] idle time before a waiting sink asks again
  FaultOptions faults;            ///< injected on every datagram this process sends
};

/// Counters of one process' transport, for reports and tests.
struct LcmStats {
  std::uint64_t data_sent = 0, retransmitted = 0, acks_sent = 0, nacks_sent = 0;
  std::uint64_t duplicates = 0, rejected = 0;
  std::uint64_t dropped = 0, duplicated = 0, reordered = 0, delayed = 0;  // injected
  std::uint64_t datagrams_out = 0;  ///< handed to LCM's publish (all channels)
  std::uint64_t datagrams_in = 0;   ///< read from the network (all channels)
};

/// DSAAM over LCM, for one node per process. Each flow is the LCM channel of its name and
/// carries the LCM encoding of the real payload type, followed by DSAAM's header
/// (dsaam.header_t: t, next, seq, source, topology, CRC), so lcm-spy and lcm-logger decode
/// every flow. Lossless over lossy UDP:
/// - credit backpressure: a sink acknowledges consumption (dsaam.ack_t on channel
///   DSAAM_ACK/<sink>/<source>, batched per source node); a source never has more than the
///   sink's buffer emitted-but-unconsumed;
/// - reliability: sequence numbers; a sink that sees a gap, or waits idle, sends its
///   receive count (a NACK) and the source retransmits from there; duplicates are
///   dropped and re-acknowledged; out-of-order datagrams wait in the sink's buffer;
/// - start barrier and liveness: dsaam.hello_t every hello_period_s; the node starts when
///   every peer (source or sink of its flows) is present; a peer silent for
///   peer_timeout_s, or one that aborted, stops this node with an error naming it.
/// Receiving: on a udpm URL the node's own thread reads the group's socket (UdpmReceiver:
/// no LCM read thread, the kernel drops other channels); on any other LCM provider, LCM
/// subscriptions with unbounded queues. The socket receive buffer is raised
/// (recv_buf_size), so neither drops what the kernel delivered.
class LcmTransport final : public Transport {
 public:
  /// @param node the node this process hosts.
  LcmTransport(std::string node, LcmOptions options = {});
  ~LcmTransport() override;

  void connect(const Topology& topology) override;
  std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) override;
  std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                        Signal& signal) override;

  /// Runs `node` (attached to this transport) to the end: start barrier, run, then stay
  /// until every sink has received everything and every source has finished.
  /// @throws std::runtime_error on a missing or dead peer, ContractError, NodeError.
  void run(Node& node);

  LcmStats stats() const;

  // Internal state (implementation detail).
  struct OutFlow;
  struct InFlow;

 private:
  friend class LcmOutputPort;
  friend class LcmInputPort;
  using Clock = std::chrono::steady_clock;
  void publish(const std::string& channel, const std::vector<std::uint8_t>& data);
  void hello_loop();
  void pump(int timeout_ms);
  void check_peers(Clock::time_point now);
  void on_data(InFlow& in, const std::uint8_t* data, std::size_t len);
  void on_acks(const std::uint8_t* data, std::size_t len);
  void on_ack(OutFlow& out, const std::string& sink, std::int64_t consumed, std::int64_t received,
              bool waiting);
  void on_hello(const std::uint8_t* data, std::size_t len);
  /// One dsaam.ack_t for these inputs (flag: NACK).
  void send_acks(const std::vector<std::pair<InFlow*, bool>>& entries);
  void send_hello(std::int8_t phase, const std::string& reason = {});
  /// Timers of a waiting node: pending acks, NACKs and retransmissions. `idle` is how
  /// long the node has been waiting.
  void service(Clock::time_point now, Clock::duration idle);
  void fail(const std::string& what);
  void check();
  bool delivered_all();
  bool sources_done();
  void reject(const std::string& flow, const std::string& why);

  std::string node_;
  LcmOptions opt_;
  std::uint64_t node_id_ = 0;
  std::uint64_t topology_ = 0;
  void* lcm_ = nullptr;  // lcm_t*
  std::unique_ptr<FaultInjector> faults_;
  std::map<std::string, std::unique_ptr<OutFlow>> outs_;
  std::map<std::string, std::unique_ptr<InFlow>> ins_;
  std::vector<std::string> source_peers_;

  mutable std::mutex mu_;  // peers' state, error, stats
  struct Peer {
    bool seen = false;
    std::int8_t phase = 0;
    Clock::time_point last_heard;
  };
  std::map<std::string, Peer> peer_state_;
  std::string error_;
  std::map<std::string, int> reject_logged_;
  LcmStats stats_;
  std::atomic<std::int8_t> phase_{0};
  std::atomic<Time> time_{0};
  std::vector<Signal*> signals_;
  using Route = std::function<void(const std::uint8_t*, std::size_t)>;
  std::map<std::string, Route> routes_;     // channel -> its handler
  std::unique_ptr<UdpmReceiver> receiver_;  // udpm URLs; else LCM subscriptions of routes_
  std::atomic<std::uint64_t> datagrams_out_{0};
  std::uint64_t datagrams_in_ = 0;  // through LCM subscriptions
  std::atomic<bool> stop_{false};
  std::thread hello_thread_;  // presence broadcast (hello_loop)
  std::mutex hello_mu_;       // with hello_cv_: wakes hello_loop to stop
  std::condition_variable hello_cv_;
};

}  // namespace dsaam::lcm
