// SPDX-License-Identifier: MIT
#include "dsaam/lcm/lcm_transport.hpp"

#include <lcm/lcm.h>

#include <algorithm>
#include <deque>
#include <dsaam/ack_t.hpp>
#include <dsaam/hello_t.hpp>
#include <stdexcept>

#include "dsaam/envelope.hpp"
#include "dsaam/error.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/log.hpp"

namespace dsaam::lcm {

using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kHelloChannel = "DSAAM_HELLO";
constexpr int kMaxLoggedRejects = 5;                              // per flow and reason
constexpr auto kRetransmitAfter = std::chrono::milliseconds(20);  // source-side timer
constexpr auto kNackMinGap = std::chrono::microseconds(200);      // between two NACKs
constexpr double kNackBackoffMax = 40;                            // x nack_delay_s

std::string with_recv_buf(std::string url) {
  if (url.find("recv_buf_size") != std::string::npos || url.rfind("udpm://", 0) != 0) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") +
         "recv_buf_size=" + std::to_string(kDefaultRecvBuf);
}

// The acknowledgements of `sink` to `source`: one channel per pair, so that each ack
// reaches the one process that needs it.
std::string ack_channel(const std::string& sink, const std::string& source) {
  return "DSAAM_ACK/" + sink + "/" + source;
}

template <class T>
bool decode_lcm(T& v, const std::uint8_t* data, std::size_t len) {
  try {
    return v.decode(data, 0, static_cast<int>(len)) == static_cast<int>(len);
  } catch (const std::exception&) {
    return false;  // e.g. a string length that makes std::string throw
  }
}

template <class T>
std::vector<std::uint8_t> encode_lcm(const T& v) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(v.getEncodedSize()));
  v.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

}  // namespace

struct LcmTransport::OutFlow {
  const FlowDesc* flow = nullptr;
  std::mutex mu;
  std::vector<std::int64_t> consumed, received, queue;
  std::deque<std::vector<std::uint8_t>> unacked;  // datagrams of seq [base, sent)
  std::int64_t base = 0;
  std::int64_t sent = 0;
  Clock::time_point last_retransmit{};
  Signal* signal = nullptr;

  bool credit() const {
    for (std::size_t s = 0; s < consumed.size(); ++s)
      if (sent >= consumed[s] + queue[s]) return false;
    return true;
  }
  std::int64_t min_received() const {
    std::int64_t m = sent;
    for (auto r : received) m = std::min(m, r);
    return m;
  }
};

struct LcmTransport::InFlow {
  const FlowDesc* flow = nullptr;
  std::int64_t queue = 0;
  std::mutex mu;
  std::map<std::int64_t, Message> buffer;  // [consumed, received) checked, then out of order
  std::int64_t consumed = 0;
  std::int64_t received = 0;
  Time expected_t = 0;      // timestamp message #received must carry
  std::int64_t acked = -1;  // `consumed` in the last ack sent
  Clock::time_point last_nack{};
  Clock::time_point last_ack{};  // when our last ack or NACK went out
  double nack_backoff = 1;
  Signal* signal = nullptr;

  /// The source may be blocked on our credit: it has sent (at least) everything our last
  /// ack allowed, and we have consumed since. Only then is an ack urgent; otherwise it
  /// waits for the next one (fewer datagrams: each one costs every process a receive).
  bool credit_due() const { return consumed > acked && received - acked >= queue; }
};

class LcmOutputPort final : public OutputPort {
 public:
  LcmOutputPort(LcmTransport& tr, LcmTransport::OutFlow& f) : tr_(tr), f_(f) {}
  bool try_send(const Message& m) override {
    buf_.clear();
    encode_data(*f_.flow->codec, m, tr_.node_id_, tr_.topology_, buf_);
    {
      std::lock_guard<std::mutex> lock(f_.mu);
      if (!f_.credit()) return false;
      if (static_cast<std::int64_t>(m.seq) != f_.sent)
        throw std::logic_error("lcm transport: flow '" + f_.flow->name + "' sends #" +
                               std::to_string(m.seq) + " after #" + std::to_string(f_.sent - 1));
      if (!f_.consumed.empty()) f_.unacked.push_back(buf_);
      ++f_.sent;
    }
    tr_.publish(f_.flow->name, buf_);
    std::lock_guard<std::mutex> lock(tr_.mu_);
    ++tr_.stats_.data_sent;
    return true;
  }
  bool writable() override {
    std::lock_guard<std::mutex> lock(f_.mu);
    return f_.credit();
  }

 private:
  LcmTransport& tr_;
  LcmTransport::OutFlow& f_;
  std::vector<std::uint8_t> buf_;
};

class LcmInputPort final : public InputPort {
 public:
  LcmInputPort(LcmTransport& tr, LcmTransport::InFlow& f) : tr_(tr), f_(f) {}
  const Message* front() override {
    std::lock_guard<std::mutex> lock(f_.mu);
    if (f_.consumed >= f_.received) return nullptr;
    return &f_.buffer.at(f_.consumed);
  }
  void pop() override {
    bool ack;
    {
      std::lock_guard<std::mutex> lock(f_.mu);
      f_.buffer.erase(f_.consumed);
      ++f_.consumed;
      f_.nack_backoff = 1;
      ack = f_.credit_due();
    }
    if (ack) tr_.send_acks({{&f_, false}});
  }

 private:
  LcmTransport& tr_;
  LcmTransport::InFlow& f_;
};

LcmTransport::LcmTransport(std::string node, LcmOptions options)
    : node_(std::move(node)), opt_(std::move(options)), node_id_(hash_name(node_)) {
  FaultOptions f = opt_.faults;
  f.seed = f.seed * 0x9e3779b97f4a7c15ull + node_id_;  // seeded from the run seed and the node
  faults_ = std::make_unique<FaultInjector>(f, [this](const std::string& ch,
                                                      const std::vector<std::uint8_t>& d) {
    lcm_publish(static_cast<lcm_t*>(lcm_), ch.c_str(), d.data(), static_cast<unsigned>(d.size()));
    ++datagrams_out_;
  });
  lcm_ = lcm_create(with_recv_buf(opt_.url).c_str());
  if (!lcm_)
    throw std::runtime_error("node '" + node_ + "': cannot open LCM at '" + opt_.url + "'");
}

LcmTransport::~LcmTransport() {
  {
    std::lock_guard<std::mutex> lock(hello_mu_);
    stop_ = true;
  }
  hello_cv_.notify_all();
  if (hello_thread_.joinable()) hello_thread_.join();
  lcm_destroy(static_cast<lcm_t*>(lcm_));
}

void LcmTransport::publish(const std::string& channel, const std::vector<std::uint8_t>& data) {
  faults_->send(channel, data);
}

void LcmTransport::connect(const Topology& topology) {
  topology_ = topology_id(topology);
  std::vector<std::string> peers;
  for (const auto& f : topology.flows()) {
    const bool source = f.source == node_;
    bool sink = false;
    for (const auto& k : f.sinks) sink = sink || k.node == node_;
    if (source) {
      auto o = std::make_unique<OutFlow>();
      o->flow = &f;
      for (const auto& k : f.sinks) {
        o->consumed.push_back(0);
        o->received.push_back(0);
        o->queue.push_back(static_cast<std::int64_t>(k.queue));
        peers.push_back(k.node);
      }
      outs_[f.name] = std::move(o);
    }
    if (sink) {
      auto i = std::make_unique<InFlow>();
      i->flow = &f;
      i->expected_t = f.start;
      for (const auto& k : f.sinks)
        if (k.node == node_) i->queue = static_cast<std::int64_t>(k.queue);
      ins_[f.name] = std::move(i);
      peers.push_back(f.source);
      source_peers_.push_back(f.source);
    }
  }
  std::sort(peers.begin(), peers.end());
  peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
  std::sort(source_peers_.begin(), source_peers_.end());
  source_peers_.erase(std::unique(source_peers_.begin(), source_peers_.end()), source_peers_.end());
  for (const auto& p : peers) peer_state_[p] = Peer{};

  for (auto& [name, in] : ins_) {
    InFlow* f = in.get();
    routes_[name] = [this, f](const std::uint8_t* d, std::size_t n) { on_data(*f, d, n); };
  }
  std::vector<std::string> sink_nodes;
  for (auto& [name, out] : outs_)
    for (const auto& k : out->flow->sinks) sink_nodes.push_back(k.node);
  for (const auto& k : sink_nodes)
    routes_[ack_channel(k, node_)] = [this](const std::uint8_t* d, std::size_t n) {
      on_acks(d, n);
    };
  routes_[kHelloChannel] = [this](const std::uint8_t* d, std::size_t n) { on_hello(d, n); };

  if (const auto udpm = parse_udpm_url(with_recv_buf(opt_.url))) {
    std::vector<std::string> channels;
    for (const auto& [channel, route] : routes_) channels.push_back(channel);
    try {
      receiver_ = std::make_unique<UdpmReceiver>(*udpm, channels);
    } catch (const std::exception& e) {
      throw std::runtime_error("node '" + node_ + "': " + e.what());
    }
  } else {
    // LCM channel names are regular expressions: escape the flow names.
    auto exact = [](const std::string& name) {
      std::string r;
      for (char c : name) {
        if (std::string(".[]{}()\\*+?^$|").find(c) != std::string::npos) r += '\\';
        r += c;
      }
      return r;
    };
    for (auto& [channel, route] : routes_) {
      lcm_subscription_t* sub = lcm_subscribe(
          static_cast<lcm_t*>(lcm_), exact(channel).c_str(),
          [](const lcm_recv_buf_t* rb, const char*, void* u) {
            (*static_cast<Route*>(u))(static_cast<const std::uint8_t*>(rb->data), rb->data_size);
          },
          &route);
      if (!sub)
        throw std::runtime_error("node '" + node_ + "': cannot subscribe to LCM channel '" +
                                 channel + "'");
      lcm_subscription_set_queue_capacity(sub, 0);  // unbounded: the credits bound it
    }
  }
  hello_thread_ = std::thread([this] { hello_loop(); });
}

std::unique_ptr<OutputPort> LcmTransport::open_output(const FlowDesc& flow, Signal& signal) {
  auto it = outs_.find(flow.name);
  if (it == outs_.end())
    throw std::logic_error("node '" + node_ + "' is not the source of flow '" + flow.name + "'");
  it->second->signal = &signal;
  signals_.push_back(&signal);
  return std::make_unique<LcmOutputPort>(*this, *it->second);
}

std::unique_ptr<InputPort> LcmTransport::open_input(const FlowDesc& flow, std::size_t,
                                                    Signal& signal) {
  auto it = ins_.find(flow.name);
  if (it == ins_.end())
    throw std::logic_error("node '" + node_ + "' is not a sink of flow '" + flow.name + "'");
  it->second->signal = &signal;
  signals_.push_back(&signal);
  return std::make_unique<LcmInputPort>(*this, *it->second);
}

void LcmTransport::reject(const std::string& flow, const std::string& why) {
  std::lock_guard<std::mutex> lock(mu_);
  ++stats_.rejected;
  const std::string key = flow + ": " + why.substr(0, why.find_first_of("0123456789"));
  const int n = ++reject_logged_[key];
  if (n <= kMaxLoggedRejects)
    log_line("dsaam[lcm] node " + node_ + ": rejected datagram on '" + flow + "': " + why +
             (n == kMaxLoggedRejects ? " (further such rejections not logged)" : ""));
}

void LcmTransport::on_data(InFlow& in, const std::uint8_t* data, std::size_t len) {
  DecodedData d = decode_data(*in.flow->codec, data, len);
  if (!d.ok) return reject(in.flow->name, d.error);
  if (d.topology != topology_) return reject(in.flow->name, "datagram of another topology");
  if (d.source_id != hash_name(in.flow->source))
    return reject(in.flow->name, "unknown source (not node '" + in.flow->source + "')");
  const auto seq = static_cast<std::int64_t>(d.message.seq);
  bool progressed = false, gap = false, duplicate = false, credit = false;
  {
    std::lock_guard<std::mutex> lock(in.mu);
    if (seq < in.received || in.buffer.count(seq)) {
      duplicate = true;
    } else if (seq >= in.consumed + in.queue) {
      std::string why = "message #" + std::to_string(seq) +
                        " is beyond the sink's buffer (consumed " + std::to_string(in.consumed) +
                        ", queue " + std::to_string(in.queue) +
                        "): the source ignored backpressure";
      in.mu.unlock();
      reject(in.flow->name, why);
      in.mu.lock();
      return;
    } else {
      in.buffer.emplace(seq, std::move(d.message));
      // Extend the gap-free prefix, checking the time contract link by link.
      for (auto it = in.buffer.find(in.received); it != in.buffer.end() && it->first == in.received;
           it = in.buffer.find(in.received)) {
        if (it->second.t != in.expected_t) {
          const std::string why =
              "message #" + std::to_string(it->first) + " has t=" + std::to_string(it->second.t) +
              " but the flow's next timestamp is t=" + std::to_string(in.expected_t) +
              " (time contract)";
          in.buffer.erase(it);
          in.mu.unlock();
          reject(in.flow->name, why);
          in.mu.lock();
          break;
        }
        in.expected_t = it->second.next;
        ++in.received;
        progressed = true;
      }
      gap = in.buffer.size() > static_cast<std::size_t>(in.received - in.consumed);
      credit = progressed && in.credit_due();
    }
  }
  if (duplicate) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.duplicates;
    }
    send_acks({{&in, false}});  // our ack may have been lost
  }
  if (gap || credit) send_acks({{&in, gap}});
  if (progressed && in.signal) in.signal->notify();
}

namespace {
// LCM 1.3.1 sizes arrays before checking them against the buffer: check the count of an
// ack_t first (fingerprint, utime, sink string, topology_id, num_flows).
bool plausible_ack(const std::uint8_t* d, std::size_t len) {
  auto be32 = [&](std::size_t at) {
    return static_cast<std::int32_t>(std::uint32_t{d[at]} << 24 | std::uint32_t{d[at + 1]} << 16 |
                                     std::uint32_t{d[at + 2]} << 8 | std::uint32_t{d[at + 3]});
  };
  std::size_t at = 16;
  if (len < at + 4) return false;
  const std::int32_t sink_len = be32(at);
  if (sink_len < 1 || static_cast<std::size_t>(sink_len) > len) return false;
  at += 4 + static_cast<std::size_t>(sink_len) + 8;
  if (len < at + 4) return false;
  const std::int32_t n = be32(at);
  return n >= 0 && static_cast<std::size_t>(n) * 21 <= len;  // >= 21 bytes an entry
}
}  // namespace

void LcmTransport::on_acks(const std::uint8_t* data, std::size_t len) {
  ack_t a;
  if (!plausible_ack(data, len) || !decode_lcm(a, data, len))
    return reject("DSAAM_ACK", "malformed dsaam.ack_t");
  if (static_cast<std::uint64_t>(a.topology_id) != topology_)
    return reject("DSAAM_ACK/" + a.sink, "ack of another topology");
  for (std::size_t e = 0; e < static_cast<std::size_t>(a.num_flows); ++e) {
    auto it = outs_.find(a.flow[e]);
    if (it == outs_.end()) continue;  // another source's flow, in the same batch
    on_ack(*it->second, a.sink, a.consumed[e], a.received[e], a.waiting[e] != 0);
  }
}

void LcmTransport::on_ack(OutFlow& out, const std::string& sink, std::int64_t consumed,
                          std::int64_t received, bool waiting) {
  std::size_t s = 0;
  while (s < out.flow->sinks.size() && out.flow->sinks[s].node != sink) ++s;
  if (s == out.flow->sinks.size())
    return reject(out.flow->name, "ack from '" + sink + "', which is not a sink of the flow");
  std::vector<std::vector<std::uint8_t>> resend;
  {
    std::lock_guard<std::mutex> lock(out.mu);
    if (consumed > out.sent || received > out.sent || consumed > received || consumed < 0) {
      const std::string why = "ack from '" + sink + "' claims consumed " +
                              std::to_string(consumed) + ", received " + std::to_string(received) +
                              " of " + std::to_string(out.sent) + " sent";
      out.mu.unlock();
      reject(out.flow->name, why);
      out.mu.lock();
      return;
    }
    out.consumed[s] = std::max(out.consumed[s], consumed);
    out.received[s] = std::max(out.received[s], received);
    const std::int64_t keep = out.min_received();
    while (out.base < keep && !out.unacked.empty()) {
      out.unacked.pop_front();
      ++out.base;
    }
    const auto now = Clock::now();
    if (waiting && received < out.sent && now - out.last_retransmit > kNackMinGap) {
      for (std::int64_t k = std::max(received, out.base); k < out.sent; ++k)
        resend.push_back(out.unacked[static_cast<std::size_t>(k - out.base)]);
      out.last_retransmit = now;
    }
  }
  for (const auto& d : resend) publish(out.flow->name, d);
  if (!resend.empty()) {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.retransmitted += resend.size();
  }
  if (out.signal) out.signal->notify();
}

void LcmTransport::send_acks(const std::vector<std::pair<InFlow*, bool>>& entries) {
  // One datagram per source node, on the channel only that source listens to.
  std::map<std::string, ack_t> by_source;
  std::uint64_t nacks = 0;
  for (const auto& [in, nack] : entries) {
    ack_t& a = by_source[in->flow->source];
    std::lock_guard<std::mutex> lock(in->mu);
    a.flow.push_back(in->flow->name);
    a.consumed.push_back(in->consumed);
    a.received.push_back(in->received);
    a.waiting.push_back(nack ? 1 : 0);
    in->acked = in->consumed;
    in->last_ack = Clock::now();
    if (nack) {
      in->last_nack = Clock::now();
      ++nacks;
    }
  }
  for (auto& [source, a] : by_source) {
    a.utime = time_.load();
    a.sink = node_;
    a.topology_id = static_cast<std::int64_t>(topology_);
    a.num_flows = static_cast<std::int32_t>(a.flow.size());
    publish(ack_channel(node_, source), encode_lcm(a));
  }
  std::lock_guard<std::mutex> lock(mu_);
  stats_.acks_sent += by_source.size();
  stats_.nacks_sent += nacks;
}

void LcmTransport::send_hello(std::int8_t phase, const std::string& reason) {
  hello_t h;
  h.utime = time_.load();
  h.node = node_;
  h.topology_id = static_cast<std::int64_t>(topology_);
  h.phase = phase;
  h.reason = reason;
  publish(kHelloChannel, encode_lcm(h));
}

void LcmTransport::on_hello(const std::uint8_t* data, std::size_t len) {
  hello_t h;
  if (!decode_lcm(h, data, len)) return reject(kHelloChannel, "malformed dsaam.hello_t");
  std::lock_guard<std::mutex> lock(mu_);
  auto it = peer_state_.find(h.node);
  if (it == peer_state_.end()) return;  // another node of the system, or another system
  if (static_cast<std::uint64_t>(h.topology_id) != topology_) {
    if (error_.empty())
      error_ = "node '" + node_ + "': peer '" + h.node +
               "' runs a different topology (started from another file or version?)";
  } else {
    it->second.seen = true;
    it->second.phase = std::max(it->second.phase, h.phase);
    it->second.last_heard = Clock::now();
    if (h.phase == hello_t::PHASE_ABORTED && error_.empty())
      error_ = "node '" + node_ + "': peer '" + h.node + "' aborted: " + h.reason;
  }
  if (!error_.empty())
    for (Signal* s : signals_) s->notify();
}

void LcmTransport::fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (error_.empty()) error_ = what;
  }
  for (Signal* s : signals_) s->notify();
}

void LcmTransport::check() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_.empty()) throw std::runtime_error(error_);
}

void LcmTransport::hello_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(opt_.hello_period_s));
  // Held datagrams (injected delay and reorder) are released every millisecond; without
  // faults this thread only wakes to say hello (a wake-up costs a running node a core).
  const auto tick = opt_.faults.any()
                        ? std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(1))
                        : period;
  for (;;) {
    send_hello(phase_.load());
    const auto until = Clock::now() + period;
    do {
      {
        std::unique_lock<std::mutex> lock(hello_mu_);
        if (hello_cv_.wait_until(lock, std::min(until, Clock::now() + tick),
                                 [this] { return stop_.load(); }))
          return;
      }
      faults_->flush_due();
    } while (Clock::now() < until);
  }
}

void LcmTransport::pump(int timeout_ms) {
  if (receiver_) {
    receiver_->receive(timeout_ms,
                       [this](const std::string& channel, const std::uint8_t* d, std::size_t n) {
                         const auto it = routes_.find(channel);
                         if (it != routes_.end()) it->second(d, n);
                       });
    return;
  }
  auto* lcm = static_cast<lcm_t*>(lcm_);
  if (lcm_handle_timeout(lcm, timeout_ms) <= 0) return;
  ++datagrams_in_;
  // Drain what else is there, without blocking.
  for (int i = 0; i < 10000 && lcm_handle_timeout(lcm, 0) > 0; ++i) ++datagrams_in_;
}

void LcmTransport::check_peers(Clock::time_point now) {
  // Liveness: a running peer that went silent has died. Called right after pump() has
  // drained what arrived, so a busy node does not mistake its own backlog for silence.
  const auto peer_timeout = std::chrono::duration<double>(opt_.peer_timeout_s);
  std::string dead;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (phase_ == hello_t::PHASE_RUNNING)
      for (const auto& [name, p] : peer_state_)
        if (p.seen && p.phase < hello_t::PHASE_DONE && now - p.last_heard > peer_timeout)
          dead += (dead.empty() ? "'" : ", '") + name + "'";
  }
  if (!dead.empty())
    fail("node '" + node_ + "': no word from node " + dead + " for " +
         std::to_string(opt_.peer_timeout_s).substr(0, 4) + " s (it stopped or died)");
}

void LcmTransport::service(Clock::time_point now, Clock::duration idle) {
  faults_->flush_due();
  std::vector<std::pair<InFlow*, bool>> acks;
  for (auto& [name, in] : ins_) {
    bool ack = false, nack = false;
    {
      std::lock_guard<std::mutex> lock(in->mu);
      // Urgent credit; and, once idle a while, our credit again every kRetransmitAfter,
      // even if unchanged: the last one may have been lost while the source waits for it
      // and we wait for that source on another flow (no gap, no NACK would repair it).
      ack = in->credit_due() || (idle > kRetransmitAfter && now - in->last_ack > kRetransmitAfter);
      const auto delay = std::chrono::duration<double>(opt_.nack_delay_s * in->nack_backoff);
      if (in->consumed == in->received && idle > delay && now - in->last_nack > delay) {
        nack = true;
        in->nack_backoff = std::min(in->nack_backoff * 2, kNackBackoffMax);
      }
    }
    if (ack || nack) acks.push_back({in.get(), nack});
  }
  send_acks(acks);
  for (auto& [name, out] : outs_) {
    std::vector<std::vector<std::uint8_t>> resend;
    {
      std::lock_guard<std::mutex> lock(out->mu);
      if (out->min_received() < out->sent && idle > kRetransmitAfter &&
          now - out->last_retransmit > kRetransmitAfter) {
        for (std::int64_t k = std::max(out->min_received(), out->base); k < out->sent; ++k)
          resend.push_back(out->unacked[static_cast<std::size_t>(k - out->base)]);
        out->last_retransmit = now;
      }
    }
    for (const auto& d : resend) publish(out->flow->name, d);
    if (!resend.empty()) {
      std::lock_guard<std::mutex> lock(mu_);
      stats_.retransmitted += resend.size();
    }
  }
}

bool LcmTransport::delivered_all() {
  for (auto& [name, out] : outs_) {
    std::lock_guard<std::mutex> lock(out->mu);
    if (out->min_received() < out->sent) return false;
  }
  return true;
}

bool LcmTransport::sources_done() {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& p : source_peers_)
    if (peer_state_[p].phase < hello_t::PHASE_DONE) return false;
  return true;
}

void LcmTransport::run(Node& node) {
  const auto t0 = Clock::now();
  try {
    // Start barrier: every peer is subscribed (it says hello only after subscribing).
    for (;;) {
      check();
      std::string missing;
      {
        std::lock_guard<std::mutex> lock(mu_);
        for (const auto& [name, p] : peer_state_)
          if (!p.seen) missing += (missing.empty() ? "'" : ", '") + name + "'";
      }
      if (missing.empty()) break;
      if (Clock::now() - t0 > std::chrono::duration<double>(opt_.start_timeout_s))
        throw std::runtime_error("node '" + node_ + "': node " + missing +
                                 " did not appear within " +
                                 std::to_string(opt_.start_timeout_s).substr(0, 4) + " s");
      pump(2);
    }
    phase_ = hello_t::PHASE_RUNNING;
    send_hello(phase_);
    {
      // Peers heard during the barrier count as heard now: the liveness clock starts here.
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [name, p] : peer_state_) p.last_heard = Clock::now();
    }
    // This thread also receives: when the node waits, it reads the network until the node
    // can go on. On udpm the socket wakes it directly (UdpmReceiver), so a message crosses
    // no thread boundary in the sink; on other providers LCM's read thread wakes it
    // through LCM's file descriptor.
    for (;;) {
      check();
      if (node.run() == RunStatus::kFinished) break;
      time_ = node.time();
      const auto idle_since = Clock::now();
      service(idle_since, {});  // credits out before we wait
      pump(0);
      while (!node.ready()) {
        check();
        pump(1);
        const auto now = Clock::now();
        check_peers(now);
        service(now, now - idle_since);
      }
    }
    time_ = node.time();
    // Stay until every sink has everything we sent and every source has finished (they may
    // still need our acknowledgements).
    const auto linger_since = Clock::now();
    while (!(delivered_all() && sources_done())) {
      check();
      if (delivered_all() && phase_ != hello_t::PHASE_DONE) {
        phase_ = hello_t::PHASE_DONE;
        send_hello(phase_);
      }
      pump(1);
      const auto now = Clock::now();
      check_peers(now);
      service(now, now - linger_since);
    }
    phase_ = hello_t::PHASE_DONE;
    for (int i = 0; i < 5; ++i) {  // a lost goodbye would look like a death
      send_hello(phase_);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  } catch (const std::exception& e) {
    phase_ = hello_t::PHASE_ABORTED;
    std::string why = e.what();
    const std::string blocked = node.blocked_on();
    if (!blocked.empty()) why += "; node '" + node_ + "' was waiting for " + blocked;
    for (int i = 0; i < 5; ++i) {
      send_hello(phase_, why);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    throw std::runtime_error(why);
  }
}

LcmStats LcmTransport::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  LcmStats s = stats_;
  s.dropped = faults_->dropped();
  s.duplicated = faults_->duplicated();
  s.reordered = faults_->reordered();
  s.delayed = faults_->delayed();
  s.datagrams_out = datagrams_out_.load();
  s.datagrams_in = receiver_ ? receiver_->datagrams() : datagrams_in_;
  return s;
}

}  // namespace dsaam::lcm
