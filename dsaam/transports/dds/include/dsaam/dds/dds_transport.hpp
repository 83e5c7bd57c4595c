// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dsaam/dds/dds_config.hpp"
#include "dsaam/peer_runtime.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::dds {

/// A node's phase, as its presence says (the value on the wire).
using Phase = PeerPhase;

/// Counters of one process' transport, for reports and tests.
struct DdsStats {
  std::uint64_t data_sent = 0;         ///< envelopes written
  std::uint64_t credits_sent = 0;      ///< Credit samples written
  std::uint64_t credits_received = 0;  ///< Credit samples taken
  std::uint64_t rejected = 0;          ///< samples refused (other topology, forged, ...)
  std::uint64_t max_buffered = 0;      ///< [messages] largest sink buffer seen (<= queue)
};

/// DSAAM over Cyclone DDS, for one node per process (the peer runtime over DDS).
///
/// Flows. Each flow is a topic of dsaam::dds::Envelope (t, next, seq, source id, topology
/// id, and the payload as the flow codec's bytes). QoS of its writer and readers: RELIABLE,
/// KEEP_ALL, volatile; each reader's RESOURCE_LIMITS max_samples is its sink's queue.
///
/// Backpressure, and how many messages are in flight. The peer runtime's credit window: a
/// source emits message #k of a flow only if k < consumed_s + queue_s for every sink s,
/// where consumed_s is the last credit (dsaam::dds::Credit) sink s sent, so the DDS system
/// blocks in the states the in-process one blocks in, and its progress is the SPIN model's.
/// At any time a flow has at most queue_s messages per sink that are emitted and not
/// consumed: written and unacknowledged in the writer's history, in the reader's cache, or
/// in the sink's buffer, together. So the reader's cache never needs more than max_samples
/// = queue_s and never rejects a sample of the source (Cyclone 0.10 would resend a rejected
/// sample only at the writer's next heartbeat: about 350 messages/s, README). A topic filter
/// keeps other writers' samples out of the cache. DDS's reliable KEEP_ALL protocol carries
/// every message and credit without loss, in order. A sink sends a credit when its source
/// may be blocked on it or half its buffer is free again (CreditPolicy::kHalfBuffer).
///
/// Start. A node is matched once every reader and writer of its flows has matched its
/// peer's (endpoints carry "<node>@<topology id>" as USER_DATA, so only the expected peers
/// of this run count); presence is dsaam::dds::Presence, one instance per node. Discovery:
/// cyclone_config(options), loopback and unicast by default.
class DdsTransport final : public PeerTransport {
 public:
  /// @param node the node this process hosts. @throws std::runtime_error if Cyclone
  ///        cannot create the domain (e.g. an unknown interface), naming it.
  DdsTransport(std::string node, DdsOptions options = {});
  ~DdsTransport() override;

  DdsStats stats() const;
  std::vector<Counter> counters() const override;
  std::vector<Counter> process_counters() const override;

 private:
  /// A flow's reader, and what its topic filter needs (it runs on Cyclone's thread).
  struct Reader {
    std::int32_t entity = 0;  // dds_entity_t
    DdsTransport* transport = nullptr;
    const PeerInput* in = nullptr;
  };

  void open_channels(const Topology& topology) override;
  void announce(PeerPhase phase, Time t, const std::string& reason) override;
  void send(PeerOutput& out, const Message& m) override;
  void send_credit(PeerInput& in) override;
  void poll(Clock::duration timeout, const std::function<bool()>& done) override;
  bool matched(std::string* missing) override;
  std::string unmatched_error(const std::string& missing, const std::string& within) const override;
  bool delivered_all() override;
  void refresh(PeerOutput& out) override;
  void refresh(PeerInput& in) override;
  void farewell(PeerPhase phase) override;

  void take_presence();
  void take_credits();
  void take_data(PeerInput& in);

  DdsOptions opt_;
  std::int32_t domain_ = 0;       // dds_entity_t
  std::int32_t participant_ = 0;  // dds_entity_t
  std::int32_t presence_writer_ = 0, presence_reader_ = 0, credit_reader_ = 0;
  std::map<std::string, std::int32_t> credit_writers_;  // source node -> writer
  std::vector<std::int32_t> writers_;                   // by output index
  std::vector<Reader> readers_;                         // by input index
  std::vector<std::uint8_t> buf_;
  std::atomic<std::uint64_t> credits_sent_{0}, credits_received_{0};
};

/// Registers "dds" in `registry`: its command-line options and its node transports.
void register_transport(TransportRegistry& registry);

}  // namespace dsaam::dds
