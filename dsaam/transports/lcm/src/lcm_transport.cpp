// SPDX-License-Identifier: MIT
#include "dsaam/lcm/lcm_transport.hpp"

#include <lcm/lcm.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dsaam/envelope.hpp"
#include "dsaam/lcm/channel_reader.hpp"
#include "lcm_messages.hpp"

namespace dsaam::lcm {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kRetransmitAfterMax = 0.020;  // [s] the repair timers of a source, and a
                                               // sink's repeat of its credit, at most
constexpr double kRepairMin = 100e-6;          // [s] a sink's NACK timer, at least
// [s] a source's retransmission timer, at least: a sink credits a message only once its
// source may be blocked on it, so an ack takes longer than a round trip, and a source that
// resends sooner resends for nothing.
constexpr double kSourceRepairMin = 1e-3;
constexpr auto kNackMinGap = std::chrono::microseconds(200);  // between two retransmissions
// A link is lossy for this long after the last sign of a loss (a gap, a duplicate, a NACK
// for something sent): its repair timers are then a few round trips.
constexpr auto kLossMemory = std::chrono::milliseconds(200);
constexpr double kNackBackoffMax = 40;  // x nack_delay_s, at most

PeerMedium lcm_medium() {
  PeerMedium m;
  m.name = "lcm";
  m.sample = "datagram";
  m.credits = CreditPolicy::kWhenBlocked;
  m.wait_slice = std::chrono::milliseconds(1);
  m.barrier_slice = std::chrono::milliseconds(2);
  m.other_topology = "datagram of another topology";
  m.unknown_source = "unknown source";
  m.credit_word = "backpressure";
  m.goodbye = std::chrono::milliseconds(5);  // a lost goodbye would look like a death
  m.goodbye_repeat = std::chrono::milliseconds(1);
  return m;
}

}  // namespace

void LcmTransport::RoundTrip::add(double sample_s) {
  // The least round trip seen, let grow by 1 % a sample so that it follows a slower link:
  // an ack may leave long after its message arrived (credits go when the source may be
  // blocked), and a repair may wait for a busy source, so samples are only upper bounds.
  min_s = sampled ? std::min(sample_s, min_s * 1.01) : sample_s;
  sampled = true;
}

LcmTransport::Clock::duration LcmTransport::RoundTrip::timeout(double lo_s, double hi_s) const {
  const double t = sampled ? std::clamp(4 * min_s, lo_s, hi_s) : hi_s;
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
}

LcmTransport::LcmTransport(std::string node, LcmOptions options)
    : PeerTransport(std::move(node), options.peer, lcm_medium()), opt_(std::move(options)) {
  FaultOptions f = opt_.faults;
  f.seed = f.seed * 0x9e3779b97f4a7c15ull + node_id();  // seeded from the run seed and the node
  faults_ = std::make_unique<FaultInjector>(f, [this](const std::string& ch, const Datagram& d) {
    lcm_publish(static_cast<lcm_t*>(lcm_), ch.c_str(), d.data(), static_cast<unsigned>(d.size()));
    ++datagrams_out_;
  });
  lcm_ = lcm_create(with_recv_buf(opt_.url).c_str());
  if (!lcm_)
    throw std::runtime_error("node '" + this->node() + "': cannot open LCM at '" + opt_.url + "'");
}

LcmTransport::~LcmTransport() {
  stop_presence();
  lcm_destroy(static_cast<lcm_t*>(lcm_));
}

void LcmTransport::publish(const std::string& channel, const Datagram& data) {
  faults_->send(channel, data);
}

void LcmTransport::open_channels(const Topology&) {
  retained_.resize(outputs().size());
  for (auto& [name, out] : outputs()) retained_[out.index].received.assign(out.consumed.size(), 0);
  repair_.resize(inputs().size());
  std::map<std::string, ChannelReader::Handler> routes;
  for (auto& [name, in] : inputs()) {
    // No ack yet: the first is due as soon as the source may be blocked on its window.
    in.credited = -1;
    PeerInput* f = &in;
    routes[name] = [this, f](const std::uint8_t* d, std::size_t n) { on_data(*f, d, n); };
  }
  for (const auto& sink : sink_nodes())
    routes[ack_channel(sink, node())] = [this](const std::uint8_t* d, std::size_t n) {
      on_acks(d, n);
    };
  routes[kHelloChannel] = [this](const std::uint8_t* d, std::size_t n) { on_hello(d, n); };

  try {
    reader_ = std::make_unique<ChannelReader>(opt_.url, lcm_, std::move(routes));
  } catch (const std::exception& e) {
    throw std::runtime_error("node '" + node() + "': " + e.what());
  }
}

void LcmTransport::send(PeerOutput& out, const Message& m) {
  buf_.clear();
  encode_data(*out.flow->codec, m, node_id(), topology_id(), buf_);
  if (!out.consumed.empty()) {
    retained_[out.index].unacked.push_back(buf_);
    retained_[out.index].sent_at.push_back(Clock::now());
  }
  publish(out.flow->name, buf_);
}

void LcmTransport::on_data(PeerInput& in, const std::uint8_t* data, std::size_t len) {
  DecodedData d = in.flow->type == FlowType::kEvent ? decode_event_data(*in.flow->codec, data, len)
                                                    : decode_data(*in.flow->codec, data, len);
  if (!d.ok) return reject(in.flow->name, d.error);
  if (!admit(in, d.topology, d.source_id)) return;
  const std::uint64_t seq = d.message.seq;
  switch (in.place(std::move(d.message))) {
    case PeerInput::Placed::kDuplicate:
      ++duplicates_;
      loss_seen_ = Clock::now();         // a resend: something was lost, or taken for lost
      return send_acks({{&in, false}});  // our ack may have been lost
    case PeerInput::Placed::kBeyond:
      return reject(in.flow->name,
                    "message #" + std::to_string(seq) + " is beyond the sink's buffer (consumed " +
                        std::to_string(in.consumed) + ", queue " + std::to_string(in.queue) +
                        "): the source ignored " + medium().credit_word);
    case PeerInput::Placed::kHeld:
      break;
  }
  // Extend the gap-free prefix, checking the time contract link by link.
  std::string breach;
  const bool progressed = in.advance(&breach);
  if (!breach.empty()) reject(in.flow->name, breach);
  Repair& r = repair_[in.index];
  if (r.hole >= 0 && in.received > r.hole) {  // the message a NACK asked for is here
    rtt_.add(std::chrono::duration<double>(Clock::now() - r.hole_nacked).count());
    r.hole = -1;
  }
  const bool gap = in.ahead() > 0;
  if (gap) loss_seen_ = Clock::now();
  if (gap || (progressed && in.credit_due(medium().credits))) send_acks({{&in, gap}});
  if (progressed) notify();
}

void LcmTransport::on_acks(const std::uint8_t* data, std::size_t len) {
  ack_t a;
  if (!plausible_ack(data, len) || !decode_lcm(a, data, len))
    return reject("DSAAM_ACK", "malformed dsaam.ack_t");
  if (static_cast<std::uint64_t>(a.topology_id) != topology_id())
    return reject("DSAAM_ACK/" + a.sink, "ack of another topology");
  for (std::size_t e = 0; e < static_cast<std::size_t>(a.num_flows); ++e)
    if (PeerOutput* out = output(a.flow[e]))  // else another source's flow, in the same batch
      on_ack(*out, a.sink, a.consumed[e], a.received[e], a.waiting[e] != 0, a.request[e]);
}

void LcmTransport::on_ack(PeerOutput& out, const std::string& sink, std::int64_t consumed,
                          std::int64_t received, bool waiting, Time request) {
  const std::size_t s = out.sink(sink);
  if (s == out.flow->sinks.size())
    return reject(out.flow->name, "ack from '" + sink + "', which is not a sink of the flow");
  if (consumed > out.sent || received > out.sent || consumed > received || consumed < 0)
    return reject(out.flow->name, "ack from '" + sink + "' claims consumed " +
                                      std::to_string(consumed) + ", received " +
                                      std::to_string(received) + " of " + std::to_string(out.sent) +
                                      " sent");
  Retained& r = retained_[out.index];
  on_request(out, s, request);
  out.consumed[s] = std::max(out.consumed[s], consumed);
  const auto now = Clock::now();
  // A round trip: the newest message this ack covers for the first time, if it was sent once.
  if (received > r.received[s] && received - 1 >= r.retransmitted_below && received - 1 >= r.base &&
      received - 1 - r.base < static_cast<std::int64_t>(r.sent_at.size()))
    rtt_.add(std::chrono::duration<double>(
                 now - r.sent_at[static_cast<std::size_t>(received - 1 - r.base)])
                 .count());
  r.received[s] = std::max(r.received[s], received);
  for (const std::int64_t keep = min_received(out); r.base < keep && !r.unacked.empty(); ++r.base) {
    r.unacked.pop_front();
    r.sent_at.pop_front();
  }
  if (waiting && received < out.sent) loss_seen_ = now;  // a NACK for something sent
  if (waiting && received < out.sent && now - r.last_retransmit > kNackMinGap)
    retransmit(out, received, now);
  notify();
}

void LcmTransport::retransmit(PeerOutput& out, std::int64_t from, Clock::time_point now,
                              Clock::duration min_age) {
  Retained& r = retained_[out.index];
  std::uint64_t n = 0;
  std::int64_t k = std::max(from, r.base);
  for (; k < out.sent; ++k, ++n) {
    const std::size_t i = static_cast<std::size_t>(k - r.base);
    if (now - r.sent_at[i] < min_age) break;
    publish(out.flow->name, r.unacked[i]);
  }
  if (n == 0) return;
  r.retransmitted_below = std::max(r.retransmitted_below, k);
  r.last_retransmit = now;
  retransmitted_ += n;
}

std::int64_t LcmTransport::min_received(const PeerOutput& out) const {
  std::int64_t m = out.sent;
  for (const std::int64_t r : retained_[out.index].received) m = std::min(m, r);
  return m;
}

void LcmTransport::send_credit(PeerInput& in) {
  send_acks({{&in, false}});
}

void LcmTransport::send_acks(const std::vector<std::pair<PeerInput*, bool>>& entries) {
  // One datagram per source node, on the channel only that source listens to.
  std::map<std::string, ack_t> by_source;
  std::uint64_t nacks = 0;
  const auto now = Clock::now();
  for (const auto& [in, nack] : entries) {
    ack_t& a = by_source[in->flow->source];
    a.flow.push_back(in->flow->name);
    a.consumed.push_back(in->consumed);
    a.received.push_back(in->received);
    a.waiting.push_back(nack ? 1 : 0);
    a.request.push_back(in->request);
    in->credited = in->consumed;
    Repair& r = repair_[in->index];
    r.last_ack = now;
    if (nack) {
      r.last_nack = now;
      ++nacks;
      if (r.hole != in->received) {  // the first NACK for this message: a round trip starts
        r.hole = in->received;
        r.hole_nacked = now;
      }
    }
  }
  for (auto& [source, a] : by_source) {
    a.utime = time();
    a.sink = node();
    a.topology_id = static_cast<std::int64_t>(topology_id());
    a.num_flows = static_cast<std::int32_t>(a.flow.size());
    publish(ack_channel(node(), source), encode_lcm(a));
  }
  acks_sent_ += by_source.size();
  nacks_sent_ += nacks;
}

void LcmTransport::announce(PeerPhase phase, Time t, const std::string& reason) {
  hello_t h;
  h.utime = t;
  h.node = node();
  h.topology_id = static_cast<std::int64_t>(topology_id());
  h.phase = to_wire(phase);
  h.reason = reason;
  publish(kHelloChannel, encode_lcm(h));
}

void LcmTransport::on_hello(const std::uint8_t* data, std::size_t len) {
  hello_t h;
  if (!decode_lcm(h, data, len)) return reject(kHelloChannel, "malformed dsaam.hello_t");
  if (const auto phase = from_wire(h.phase))  // else not ours
    on_presence(h.node, static_cast<std::uint64_t>(h.topology_id), *phase, h.reason);
}

// Held datagrams (injected delay and reorder) are released every millisecond; without
// faults the presence thread only wakes to say hello (a wake-up costs a running node a core).
Clock::duration LcmTransport::tick_period() const {
  return opt_.faults.any()
             ? std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(1))
             : PeerTransport::tick_period();
}

void LcmTransport::tick() {
  faults_->flush_due();
}

void LcmTransport::poll(Clock::duration timeout, const std::function<bool()>&) {
  // The node's thread receives: on udpm the socket wakes it directly, so a message crosses
  // no thread boundary in the sink; on other providers LCM's read thread wakes it through
  // LCM's file descriptor.
  // Not beyond the next repair timer (service() computes it), so that a loss costs a few
  // round trips rather than the runtime's wait slice.
  const auto now = Clock::now();
  if (next_due_ != Clock::time_point::max())
    timeout = std::min(timeout, std::max(next_due_ - now, Clock::duration::zero()));
  reader_->receive(std::chrono::ceil<std::chrono::microseconds>(timeout));
}

void LcmTransport::service(Clock::time_point now, Clock::duration idle) {
  faults_->flush_due();
  // Short timers only while the link loses: on a link that loses nothing, a sink idle a few
  // round trips waits for a slow source, not for a lost datagram (on a loaded machine a
  // source may wait for a core for milliseconds), and asking again would only cost both.
  const bool lossy = now - loss_seen_ < kLossMemory;
  const auto ack_repeat = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(kRetransmitAfterMax));
  const Clock::duration repeat =
      lossy ? rtt_.timeout(kSourceRepairMin, kRetransmitAfterMax) : ack_repeat;
  const Clock::duration nack_base = lossy ? rtt_.timeout(kRepairMin, opt_.nack_delay_s)
                                          : std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(opt_.nack_delay_s));
  const auto nack_max = std::chrono::duration<double>(kNackBackoffMax * opt_.nack_delay_s);
  Clock::time_point due = Clock::time_point::max();
  auto after = [&](Clock::duration wait, Clock::time_point since) {
    due = std::min(due, std::max(since, now - idle) + wait);
  };
  std::vector<std::pair<PeerInput*, bool>> acks;
  for (auto& [name, in] : inputs()) {
    Repair& r = repair_[in.index];
    if (in.consumed != r.backoff_consumed) {  // progress: ask again soon
      r.nack_backoff = 1;
      r.backoff_consumed = in.consumed;
    }
    // Urgent credit; and, once idle a while, our credit again every kRetransmitAfterMax, even
    // if unchanged: the last one may have been lost while the source waits for it and we
    // wait for that source on another flow (no gap, no NACK would repair it). The source's
    // own timer (`repeat`, a few round trips) usually repairs that first.
    const bool ack =
        in.credit_due(medium().credits) || (idle > ack_repeat && now - r.last_ack > ack_repeat);
    const auto delay = std::min<Clock::duration>(
        std::chrono::duration_cast<Clock::duration>(nack_base * r.nack_backoff),
        std::chrono::duration_cast<Clock::duration>(nack_max));
    bool nack = false;
    if (in.consumed == in.received && idle > delay && now - r.last_nack > delay) {
      nack = true;
      r.nack_backoff = std::min(r.nack_backoff * 2, kNackBackoffMax);
    }
    if (ack || nack) acks.push_back({&in, nack});
    const Clock::time_point last = nack ? now : r.last_nack;
    if (in.consumed == in.received) after(delay, last);
    after(ack_repeat, ack ? now : r.last_ack);
  }
  send_acks(acks);
  for (auto& [name, out] : outputs()) {
    Retained& r = retained_[out.index];
    if (min_received(out) >= out.sent) continue;
    if (idle > repeat && now - r.last_retransmit > repeat) retransmit(out, min_received(out), now);
    after(repeat, r.last_retransmit);
  }
  next_due_ = due;
}

bool LcmTransport::delivered_all() {
  for (const auto& [name, out] : outputs())
    if (min_received(out) < out.sent) return false;
  return true;
}

LcmStats LcmTransport::stats() const {
  LcmStats s;
  s.data_sent = data_sent();
  s.retransmitted = retransmitted_;
  s.acks_sent = acks_sent_;
  s.nacks_sent = nacks_sent_;
  s.duplicates = duplicates_;
  s.rejected = rejected();
  s.dropped = faults_->dropped();
  s.duplicated = faults_->duplicated();
  s.reordered = faults_->reordered();
  s.delayed = faults_->delayed();
  s.datagrams_out = datagrams_out_.load();
  s.datagrams_in = reader_ ? reader_->datagrams() : 0;
  return s;
}

std::vector<Counter> LcmTransport::counters() const {
  const LcmStats s = stats();
  return {{"sent", s.data_sent},
          {"retransmitted", s.retransmitted},
          {"acks", s.acks_sent},
          {"nacks", s.nacks_sent},
          {"duplicates", s.duplicates},
          {"rejected", s.rejected},
          {"dropped", s.dropped},
          {"duplicated", s.duplicated},
          {"reordered", s.reordered},
          {"delayed", s.delayed},
          {"datagrams_out", s.datagrams_out},
          {"datagrams_in", s.datagrams_in}};
}

std::vector<Counter> LcmTransport::process_counters() const {
  const LcmStats s = stats();
  return {{"datagrams_out", s.datagrams_out},
          {"datagrams_in", s.datagrams_in},
          {"acks_sent", s.acks_sent}};
}

}  // namespace dsaam::lcm
