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

#include "dsaam/dds/dds_config.hpp"
#include "dsaam/node.hpp"
#include "dsaam/transport.hpp"

namespace dsaam::dds {

/// A node's phase, as its presence says.
enum class Phase : std::uint8_t {
  kWaiting = 0,  ///< its DDS entities exist; waiting for them to match
  kMatched = 1,  ///< every reader and writer of its flows is matched with its peers'
  kRunning = 2,  ///< running
  kDone = 3,     ///< every event before the stop time done, everything sent delivered
  kAborted = 4,  ///< stopped on an error (the presence says why)
};

/// Counters of one process' transport, for reports and tests.
struct DdsStats {
  std::uint64_t data_sent = 0;         ///< envelopes written
  std::uint64_t credits_sent = 0;      ///< Credit samples written
  std::uint64_t credits_received = 0;  ///< Credit samples taken
  std::uint64_t rejected = 0;          ///< samples refused (other topology, forged, ...)
  std::uint64_t max_buffered = 0;      ///< [messages] largest sink buffer seen (<= queue)
};

/// DSAAM over Cyclone DDS, for one node per process (same shape as lcm::LcmTransport).
///
/// Flows. Each flow is a topic of dsaam::dds::Envelope (t, next, seq, source id, topology
/// id, and the payload as the flow codec's bytes). QoS of its writer and readers: RELIABLE,
/// KEEP_ALL, volatile; each reader's RESOURCE_LIMITS max_samples is its sink's queue.
///
/// Backpressure, and how many messages are in flight. A source emits message #k of a flow
/// only if k < consumed_s + queue_s for every sink s, where consumed_s is the last credit
/// (dsaam::dds::Credit) sink s sent: exactly the in-process rule (sent - consumed <= queue),
/// so the DDS system blocks in the states the in-process one blocks in, and its progress is
/// the SPIN model's. At any time a flow has at most queue_s messages per sink that are
/// emitted and not consumed: written and unacknowledged in the writer's history, in the
/// reader's cache, or in the sink's buffer, together. So the reader's cache never needs
/// more than max_samples = queue_s and never rejects a sample of the source (Cyclone 0.10
/// would resend a rejected sample only at the writer's next heartbeat: about 350 messages/s,
/// README). A topic filter keeps other writers' samples out of the cache. DDS's reliable
/// KEEP_ALL protocol carries every message and credit without loss.
/// A sink sends a credit when its source may be blocked on it (it has received everything
/// its last credit allowed) or half its buffer is free again.
///
/// Start, stop, liveness. Every node publishes dsaam::dds::Presence every hello_period_s.
/// A node starts once every reader and writer of its flows has matched its peer's, it has
/// said so (kMatched), and every peer has said so too: no message is written before both
/// ends know each other. A peer missing after start_timeout_s is named in the error; a
/// running peer silent for peer_timeout_s has died; a peer that aborted stops this node
/// with its reason. Discovery: cyclone_config(options), loopback and unicast by default.
class DdsTransport final : public Transport {
 public:
  /// @param node the node this process hosts. @throws std::runtime_error if Cyclone
  ///        cannot create the domain (e.g. an unknown interface), naming it.
  DdsTransport(std::string node, DdsOptions options = {});
  ~DdsTransport() override;
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  /// Creates the topics, readers and writers of this node's flows, and starts saying
  /// presence. @pre `topology` outlives the transport. @throws std::runtime_error naming
  /// the entity Cyclone could not create.
  void connect(const Topology& topology) override;
  std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) override;
  std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                        Signal& signal) override;

  /// Runs `node` (attached to this transport) to the end: start barrier, run, then stay
  /// until every sink has received everything and every source has finished.
  /// @throws std::runtime_error on a missing or dead peer, ContractError, NodeError.
  void run(Node& node);

  DdsStats stats() const;

  // Internal state (implementation detail).
  struct OutFlow;
  struct InFlow;

 private:
  friend class DdsOutputPort;
  friend class DdsInputPort;
  using Clock = std::chrono::steady_clock;
  struct Peer {
    bool seen = false;
    Phase phase = Phase::kWaiting;
    Clock::time_point last_heard;
  };

  void presence_loop();
  void write_presence(Phase phase, const std::string& reason = {});
  void take_presence();
  void take_credits();
  void take_data(InFlow& in);
  void send_credit(InFlow& in);
  /// Counts and logs (a few per flow and reason) a sample not from the flow's source.
  void reject_stranger(const InFlow& in, bool other_topology);
  /// Presence, credits and data that arrived; credits that are due.
  void service();
  bool matched(std::string* missing);
  void check_peers(Clock::time_point now);
  void fail(const std::string& what);
  void check();
  bool delivered_all();
  bool sources_done();
  void notify();

  std::string node_;
  DdsOptions opt_;
  std::uint64_t node_id_ = 0;
  std::uint64_t topology_ = 0;
  std::int32_t domain_ = 0;       // dds_entity_t
  std::int32_t participant_ = 0;  // dds_entity_t
  std::int32_t presence_writer_ = 0, presence_reader_ = 0, credit_reader_ = 0;
  std::map<std::string, std::int32_t> credit_writers_;  // source node -> writer
  std::map<std::string, std::unique_ptr<OutFlow>> outs_;
  std::map<std::string, std::unique_ptr<InFlow>> ins_;
  std::vector<std::string> credit_sinks_;  // distinct sink nodes of our flows
  std::vector<std::string> source_peers_;
  std::map<std::string, Peer> peers_;         // node thread only
  std::map<std::string, int> reject_logged_;  // under mu_
  std::atomic<Signal*> signal_{nullptr};

  mutable std::mutex mu_;  // error_, stats_, reject_logged_
  std::string error_;
  DdsStats stats_;
  std::atomic<Phase> phase_{Phase::kWaiting};
  std::atomic<Time> time_{0};
  std::mutex presence_mu_;  // with presence_cv_: stops presence_loop
  std::condition_variable presence_cv_;
  bool stop_ = false;
  std::thread presence_thread_;
};

}  // namespace dsaam::dds
