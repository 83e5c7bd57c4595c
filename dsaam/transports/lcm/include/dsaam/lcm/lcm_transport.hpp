// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dsaam/lcm/channel_reader.hpp"
#include "dsaam/lcm/fault_injector.hpp"
#include "dsaam/peer_runtime.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::lcm {

/// The LCM URL every DSAAM process uses unless told otherwise: multicast that never
/// leaves this host (ttl=0). For several hosts, use ttl=1 on a network that routes
/// 239.255.0.0/16 between them (README, "Multi-host").
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

struct LcmOptions {
  std::string url = kDefaultUrl;
  PeerOptions peer;  ///< start, liveness, pacing and identity of the run
  /// [s] idle time before a waiting sink asks again, at most: once the round trip is
  /// measured, a sink waits a few round trips (RoundTrip), at least 0.1 ms.
  double nack_delay_s = 0.003;
  FaultOptions faults;  ///< injected on every datagram this process sends
};

/// Counters of one process' transport, for reports and tests.
struct LcmStats {
  std::uint64_t data_sent = 0, retransmitted = 0, acks_sent = 0, nacks_sent = 0;
  std::uint64_t duplicates = 0, rejected = 0;
  std::uint64_t dropped = 0, duplicated = 0, reordered = 0, delayed = 0;  // injected
  std::uint64_t datagrams_out = 0;  ///< handed to LCM's publish (all channels)
  std::uint64_t datagrams_in = 0;   ///< read from the network (all channels)
};

/// DSAAM over LCM, for one node per process (the peer runtime over UDP multicast). Each
/// flow is the LCM channel of its name and carries the flow's envelope (the LCM encoding of
/// the payload, then dsaam.header_t: dsaam/envelope.hpp), so lcm-spy and lcm-logger decode
/// every flow. Lossless over lossy UDP:
/// - credits: a sink acknowledges consumption (dsaam.ack_t on channel
///   DSAAM_ACK/<sink>/<source>, batched per source node) when its source may be blocked on
///   it (CreditPolicy::kWhenBlocked);
/// - reliability: sequence numbers; a sink that sees a gap, or waits idle, sends its
///   receive count (a NACK) and the source retransmits from there; duplicates are
///   dropped and re-acknowledged; out-of-order datagrams wait in the sink's buffer;
/// - presence: dsaam.hello_t on DSAAM_HELLO every hello_period_s; a node says hello once
///   subscribed, so it is matched from the start.
/// Receiving: the node's own thread reads its channels (ChannelReader); the socket receive
/// buffer is raised (recv_buf_size), so nothing the kernel delivered is dropped.
class LcmTransport final : public PeerTransport {
 public:
  /// @param node the node this process hosts. @throws std::runtime_error if LCM cannot
  ///        open the URL.
  LcmTransport(std::string node, LcmOptions options = {});
  ~LcmTransport() override;

  LcmStats stats() const;
  std::vector<Counter> counters() const override;
  std::vector<Counter> process_counters() const override;

 private:
  using Datagram = std::vector<std::uint8_t>;
  /// What a source keeps of an output until every sink has received it.
  struct Retained {
    std::vector<std::int64_t> received;     // per sink: received without a gap
    std::deque<Datagram> unacked;           // datagrams of seq [base, sent)
    std::deque<Clock::time_point> sent_at;  // when each of them was first sent
    std::int64_t base = 0;
    std::int64_t retransmitted_below = 0;  // every seq below it was sent more than once
    Clock::time_point last_retransmit{};
  };
  /// A sink's repair timers of an input.
  struct Repair {
    Clock::time_point last_nack{}, last_ack{};  // when our last NACK, ack or NACK went out
    double nack_backoff = 1;
    std::int64_t backoff_consumed = 0;  // `consumed` when nack_backoff was last reset
    std::int64_t hole = -1;             // the message a NACK asked for, until it arrives
    Clock::time_point hole_nacked{};    // when the first NACK for it went out
  };
  /// The round trip to the peers: the least of the samples from a source's sends to the
  /// acks that cover them (never for a datagram sent twice: Karn's rule) and from a sink's
  /// NACKs to the repairs. The repair timers wait 4 of them, so that a loss costs a few
  /// round trips, not a fixed delay.
  struct RoundTrip {
    double min_s = 0;
    bool sampled = false;
    void add(double sample_s);
    /// 4 round trips within [lo_s, hi_s]; hi_s before the first sample.
    Clock::duration timeout(double lo_s, double hi_s) const;
  };

  void open_channels(const Topology& topology) override;
  void announce(PeerPhase phase, Time t, const std::string& reason) override;
  void send(PeerOutput& out, const Message& m) override;
  void send_credit(PeerInput& in) override;
  void poll(Clock::duration timeout, const std::function<bool()>& done) override;
  void service(Clock::time_point now, Clock::duration idle) override;
  bool delivered_all() override;
  Clock::duration tick_period() const override;
  void tick() override;

  void publish(const std::string& channel, const Datagram& data);
  void on_data(PeerInput& in, const std::uint8_t* data, std::size_t len);
  void on_acks(const std::uint8_t* data, std::size_t len);
  void on_ack(PeerOutput& out, const std::string& sink, std::int64_t consumed,
              std::int64_t received, bool waiting, Time request);
  void on_hello(const std::uint8_t* data, std::size_t len);
  /// One dsaam.ack_t per source for these inputs (flag: NACK).
  void send_acks(const std::vector<std::pair<PeerInput*, bool>>& entries);
  /// Sends again what some sink of `out` has not received, from #from, up to the first
  /// message sent less than `min_age` ago.
  void retransmit(PeerOutput& out, std::int64_t from, Clock::time_point now,
                  Clock::duration min_age = Clock::duration::zero());
  std::int64_t min_received(const PeerOutput& out) const;

  LcmOptions opt_;
  void* lcm_ = nullptr;  // lcm_t*
  std::unique_ptr<FaultInjector> faults_;
  std::vector<Retained> retained_;                         // by output index
  std::vector<Repair> repair_;                             // by input index
  RoundTrip rtt_;                                          // node thread only
  Clock::time_point next_due_ = Clock::time_point::max();  // the earliest repair timer
  Clock::time_point loss_seen_{};                          // the last sign of a loss (node thread)
  Datagram buf_;
  std::unique_ptr<ChannelReader> reader_;  // this node's channels
  std::atomic<std::uint64_t> retransmitted_{0}, acks_sent_{0}, nacks_sent_{0}, duplicates_{0};
  std::atomic<std::uint64_t> datagrams_out_{0};
};

/// Registers "lcm" in `registry`: its command-line options and its node transports.
void register_transport(TransportRegistry& registry);

}  // namespace dsaam::lcm
