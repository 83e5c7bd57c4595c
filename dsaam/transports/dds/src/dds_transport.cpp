// SPDX-License-Identifier: MIT
#include "dsaam/dds/dds_transport.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <deque>
#include <set>
#include <stdexcept>

#include "dsaam/identity.hpp"
#include "dsaam/log.hpp"
#include "dsaam_dds.h"

namespace dsaam::dds {

using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kPresenceTopic = "dsaam_presence";
constexpr int kMaxTakePerCall = 64;   // samples taken from one reader in one call
constexpr int kMaxLoggedRejects = 5;  // per flow and reason
// How long a blocked node sleeps before it looks at presence and timers again; data and
// credits wake it at once (reader listeners notify its signal).
constexpr auto kWaitSlice = std::chrono::milliseconds(2);

std::string retcode(dds_return_t rc) {
  return dds_strretcode(rc);
}

// Throws with `what` if a DDS call failed (entities and return codes are negative then).
dds_entity_t must(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(what + ": " + retcode(e));
  return e;
}

dds_qos_t* reliable_keep_all(std::int32_t max_samples) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_resource_limits(q, max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

std::string seconds(double s) {
  return std::to_string(s).substr(0, 4);
}

// Every flow and credit endpoint carries "<node>@<topology id>" as its USER_DATA, so that a
// node counts as matched only the endpoints of the peers it expects, in its own topology
// (not a stray endpoint of another run, or of a tool, on the same topic).
std::string endpoint_tag(const std::string& node, std::uint64_t topology) {
  return node + "@" + std::to_string(topology);
}

dds_qos_t* tagged(dds_qos_t* q, const std::string& tag) {
  dds_qset_userdata(q, tag.data(), tag.size());
  return q;
}

// The tags of the endpoints `entity` (a reader: its writers; a writer: its readers) matched.
std::set<std::string> matched_tags(dds_entity_t entity, bool reader) {
  dds_instance_handle_t handles[64];
  const dds_return_t n = reader ? dds_get_matched_publications(entity, handles, 64)
                                : dds_get_matched_subscriptions(entity, handles, 64);
  std::set<std::string> tags;
  for (dds_return_t k = 0; k < std::min<dds_return_t>(n, 64); ++k) {
    dds_builtintopic_endpoint_t* ep = reader
                                          ? dds_get_matched_publication_data(entity, handles[k])
                                          : dds_get_matched_subscription_data(entity, handles[k]);
    if (!ep) continue;  // gone meanwhile
    void* data = nullptr;
    std::size_t size = 0;
    if (ep->qos && dds_qget_userdata(ep->qos, &data, &size) && data)
      tags.insert(std::string(static_cast<const char*>(data), size));
    dds_free(data);
    dds_builtintopic_free_endpoint(ep);
  }
  return tags;
}

}  // namespace

struct DdsTransport::OutFlow {
  const FlowDesc* flow = nullptr;
  dds_entity_t writer = 0;
  std::vector<std::int64_t> consumed, queue;  // per sink, in flow.sinks order
  std::int64_t sent = 0;
  std::vector<std::uint8_t> buf;

  bool credit() const {
    for (std::size_t s = 0; s < consumed.size(); ++s)
      if (sent >= consumed[s] + queue[s]) return false;
    return true;
  }
};

struct DdsTransport::InFlow {
  const FlowDesc* flow = nullptr;
  dds_entity_t reader = 0;
  std::int64_t queue = 0;
  std::deque<Message> buffer;  // [consumed, received), taken from the reader
  std::int64_t consumed = 0;
  std::int64_t received = 0;
  std::int64_t credited = 0;  // `consumed` in the last credit sent
  Time expected_t = 0;        // timestamp message #received must carry
  std::uint64_t source_id = 0;
  std::uint64_t topology = 0;
  DdsTransport* transport = nullptr;  // for the topic filter (on Cyclone's thread)

  /// A credit is due when we have consumed since the last one and either the source may be
  /// blocked on it (we have received everything our last credit allowed), or half our
  /// buffer is free again: then the source can keep the buffer filled while we consume,
  /// instead of waiting, message by message, for the credit of the one before.
  bool credit_due() const {
    return consumed > credited &&
           (received - credited >= queue || 2 * (consumed - credited) >= queue);
  }
};

class DdsOutputPort final : public OutputPort {
 public:
  DdsOutputPort(DdsTransport& tr, DdsTransport::OutFlow& f) : tr_(tr), f_(f) {}
  bool try_send(const Message& m) override {
    if (!f_.credit()) {
      tr_.take_credits();
      if (!f_.credit()) return false;
    }
    if (static_cast<std::int64_t>(m.seq) != f_.sent)
      throw std::logic_error("dds transport: flow '" + f_.flow->name + "' sends #" +
                             std::to_string(m.seq) + " after #" + std::to_string(f_.sent - 1));
    f_.buf.clear();
    f_.flow->codec->encode(m.payload.get(), f_.buf);
    dsaam_dds_Envelope e{};
    e.t = m.t;
    e.next = m.next;
    e.seq = m.seq;
    e.source_id = tr_.node_id_;
    e.topology_id = tr_.topology_;
    e.payload._buffer = f_.buf.data();
    e.payload._length = static_cast<std::uint32_t>(f_.buf.size());
    e.payload._maximum = e.payload._length;
    e.payload._release = false;
    const dds_return_t rc = dds_write(f_.writer, &e);
    if (rc != DDS_RETCODE_OK)
      throw std::runtime_error("node '" + tr_.node_ + "': writing flow '" + f_.flow->name + "' #" +
                               std::to_string(m.seq) + " failed: " + retcode(rc));
    ++f_.sent;
    std::lock_guard<std::mutex> lock(tr_.mu_);
    ++tr_.stats_.data_sent;
    return true;
  }
  bool writable() override {
    if (!f_.credit()) tr_.take_credits();
    return f_.credit();
  }

 private:
  DdsTransport& tr_;
  DdsTransport::OutFlow& f_;
};

class DdsInputPort final : public InputPort {
 public:
  DdsInputPort(DdsTransport& tr, DdsTransport::InFlow& f) : tr_(tr), f_(f) {}
  const Message* front() override {
    if (f_.buffer.empty()) tr_.take_data(f_);
    return f_.buffer.empty() ? nullptr : &f_.buffer.front();
  }
  void pop() override {
    f_.buffer.pop_front();
    ++f_.consumed;
    if (f_.credit_due()) tr_.send_credit(f_);
  }

 private:
  DdsTransport& tr_;
  DdsTransport::InFlow& f_;
};

DdsTransport::DdsTransport(std::string node, DdsOptions options)
    : node_(std::move(node)), opt_(std::move(options)), node_id_(hash_name(node_)) {
  const std::string config = cyclone_config(opt_);
  domain_ = dds_create_domain(static_cast<dds_domainid_t>(opt_.domain), config.c_str());
  if (domain_ < 0)
    throw std::runtime_error("node '" + node_ + "': cannot create DDS domain " +
                             std::to_string(opt_.domain) + " on interface(s) " +
                             list(opt_.interfaces) + ": " + retcode(domain_) +
                             " (is the interface up? is the domain already in use here?)");
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(opt_.domain), nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t rc = participant_;
    dds_delete(domain_);  // the destructor does not run for a throwing constructor
    throw std::runtime_error("node '" + node_ +
                             "': cannot create a DDS participant: " + retcode(rc));
  }
}

DdsTransport::~DdsTransport() {
  {
    std::lock_guard<std::mutex> lock(presence_mu_);
    stop_ = true;
  }
  presence_cv_.notify_all();
  if (presence_thread_.joinable()) presence_thread_.join();
  // Deleting the domain deletes every entity in it (and its listeners, synchronously).
  dds_delete(domain_);
}

void DdsTransport::notify() {
  if (Signal* s = signal_.load()) s->notify();
}

void DdsTransport::connect(const Topology& topology) {
  topology_ = topology_id(topology);
  // Every reader wakes the node's thread when a sample arrives (on Cyclone's thread).
  const std::unique_ptr<dds_listener_t, void (*)(dds_listener_t*)> listener(
      dds_create_listener(this), &dds_delete_listener);
  dds_listener_t* wake = listener.get();
  dds_lset_data_available(
      wake, [](dds_entity_t, void* self) { static_cast<DdsTransport*>(self)->notify(); });
  const std::string who = "node '" + node_ + "': ";
  const std::string tag = endpoint_tag(node_, topology_);
  std::vector<std::string> peers, sink_nodes;
  for (const auto& f : topology.flows()) {
    const bool source = f.source == node_;
    const SinkDesc* me = nullptr;
    for (const auto& k : f.sinks)
      if (k.node == node_) me = &k;
    if (!source && !me) continue;
    const dds_entity_t topic =
        must(dds_create_topic(participant_, &dsaam_dds_Envelope_desc,
                              topic_name("dsaam_flow_", f.name).c_str(), nullptr, nullptr),
             who + "cannot create the topic of flow '" + f.name + "'");
    // A node is the source or a sink of a flow, never both: the topic's filter is the sink's.
    if (source) {
      auto o = std::make_unique<OutFlow>();
      o->flow = &f;
      for (const auto& k : f.sinks) {
        o->consumed.push_back(0);
        o->queue.push_back(static_cast<std::int64_t>(k.queue));
        peers.push_back(k.node);
        sink_nodes.push_back(k.node);
      }
      // The credits keep at most `queue` messages per sink in flight: the writer's history
      // never holds more than the largest sink queue (unlimited here, not to second-guess
      // Cyclone's own accounting of unacknowledged samples).
      dds_qos_t* q = tagged(reliable_keep_all(DDS_LENGTH_UNLIMITED), tag);
      o->writer = must(dds_create_writer(participant_, topic, q, nullptr),
                       who + "cannot create the writer of flow '" + f.name + "'");
      dds_delete_qos(q);
      outs_[f.name] = std::move(o);
    }
    if (me) {
      auto i = std::make_unique<InFlow>();
      i->flow = &f;
      i->queue = static_cast<std::int64_t>(me->queue);
      i->expected_t = f.start;
      i->source_id = hash_name(f.source);
      i->topology = topology_;
      i->transport = this;
      // Only the source's samples enter the reader's cache: a stranger's samples (another
      // run, a tool) are dropped before they could take the room of the source's, which
      // the source's credit counts on. The filter runs on Cyclone's receive thread.
      dds_topic_filter filter{};
      filter.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
      filter.f.sample_arg = [](const void* sample, void* arg) {
        const auto& e = *static_cast<const dsaam_dds_Envelope*>(sample);
        auto& in = *static_cast<InFlow*>(arg);
        if (e.topology_id == in.topology && e.source_id == in.source_id) return true;
        in.transport->reject_stranger(in, e.topology_id != in.topology);
        return false;
      };
      filter.arg = i.get();
      must(dds_set_topic_filter_extended(topic, &filter),
           who + "cannot filter the topic of flow '" + f.name + "'");
      dds_qos_t* q = tagged(reliable_keep_all(static_cast<std::int32_t>(me->queue)), tag);
      i->reader = must(dds_create_reader(participant_, topic, q, wake),
                       who + "cannot create the reader of flow '" + f.name + "'");
      dds_delete_qos(q);
      if (credit_writers_.count(f.source) == 0) {
        const dds_entity_t ct =
            must(dds_create_topic(participant_, &dsaam_dds_Credit_desc,
                                  topic_name("dsaam_credit_", f.source).c_str(), nullptr, nullptr),
                 who + "cannot create the credit topic of node '" + f.source + "'");
        dds_qos_t* cq = tagged(reliable_keep_all(DDS_LENGTH_UNLIMITED), tag);
        credit_writers_[f.source] = must(dds_create_writer(participant_, ct, cq, nullptr),
                                         who + "cannot create a credit writer");
        dds_delete_qos(cq);
      }
      ins_[f.name] = std::move(i);
      peers.push_back(f.source);
      source_peers_.push_back(f.source);
    }
  }
  auto unique = [](std::vector<std::string>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  unique(peers);
  unique(sink_nodes);
  unique(source_peers_);
  credit_sinks_ = sink_nodes;
  for (const auto& p : peers) peers_[p] = Peer{};
  if (!outs_.empty()) {
    const dds_entity_t ct =
        must(dds_create_topic(participant_, &dsaam_dds_Credit_desc,
                              topic_name("dsaam_credit_", node_).c_str(), nullptr, nullptr),
             who + "cannot create its credit topic");
    dds_qos_t* cq = tagged(reliable_keep_all(DDS_LENGTH_UNLIMITED), tag);
    credit_reader_ = must(dds_create_reader(participant_, ct, cq, wake),
                          who + "cannot create its credit reader");
    dds_delete_qos(cq);
  }
  // Presence: one instance per node, the latest sample only.
  const dds_entity_t pt = must(
      dds_create_topic(participant_, &dsaam_dds_Presence_desc, kPresenceTopic, nullptr, nullptr),
      who + "cannot create the presence topic");
  dds_qos_t* pq = dds_create_qos();
  dds_qset_reliability(pq, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(pq, DDS_HISTORY_KEEP_LAST, 1);
  presence_writer_ =
      must(dds_create_writer(participant_, pt, pq, nullptr), who + "cannot create presence writer");
  presence_reader_ =
      must(dds_create_reader(participant_, pt, pq, wake), who + "cannot create presence reader");
  dds_delete_qos(pq);
  presence_thread_ = std::thread([this] { presence_loop(); });
}

std::unique_ptr<OutputPort> DdsTransport::open_output(const FlowDesc& flow, Signal& signal) {
  auto it = outs_.find(flow.name);
  if (it == outs_.end())
    throw std::logic_error("node '" + node_ + "' is not the source of flow '" + flow.name + "'");
  signal_ = &signal;
  return std::make_unique<DdsOutputPort>(*this, *it->second);
}

std::unique_ptr<InputPort> DdsTransport::open_input(const FlowDesc& flow, std::size_t,
                                                    Signal& signal) {
  auto it = ins_.find(flow.name);
  if (it == ins_.end())
    throw std::logic_error("node '" + node_ + "' is not a sink of flow '" + flow.name + "'");
  signal_ = &signal;
  return std::make_unique<DdsInputPort>(*this, *it->second);
}

void DdsTransport::fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (error_.empty()) error_ = what;
  }
  notify();
}

void DdsTransport::check() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_.empty()) throw std::runtime_error(error_);
}

void DdsTransport::take_data(InFlow& in) {
  void* samples[kMaxTakePerCall] = {};
  dds_sample_info_t infos[kMaxTakePerCall];
  bool arrived = false;
  for (;;) {
    const dds_return_t n = dds_take(in.reader, samples, infos, kMaxTakePerCall, kMaxTakePerCall);
    if (n < 0)
      return fail("node '" + node_ + "': taking flow '" + in.flow->name + "': " + retcode(n));
    for (dds_return_t k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;  // the source's writer went away: no message
      const auto& e = *static_cast<const dsaam_dds_Envelope*>(samples[k]);
      std::string why;
      if (e.topology_id != topology_) {
        why = "a message of another topology (another run on DDS domain " +
              std::to_string(opt_.domain) + "?)";
      } else if (e.source_id != in.source_id) {
        why = "a message from an unknown source (not node '" + in.flow->source + "')";
      } else if (static_cast<std::int64_t>(e.seq) != in.received) {
        why = "message #" + std::to_string(e.seq) + " where #" + std::to_string(in.received) +
              " was due (lost or duplicated)";
      } else if (e.t != in.expected_t || e.next <= e.t) {
        why = "message #" + std::to_string(e.seq) + " has t=" + std::to_string(e.t) +
              ", next=" + std::to_string(e.next) +
              " but the flow's next timestamp is t=" + std::to_string(in.expected_t) +
              " (time contract)";
      } else if (in.received >= in.consumed + in.queue) {
        why = "message #" + std::to_string(e.seq) + " is beyond the sink's buffer (consumed " +
              std::to_string(in.consumed) + ", queue " + std::to_string(in.queue) +
              "): the source ignored its credit";
      }
      Message m;
      if (why.empty()) {
        m.payload = in.flow->codec->decode(e.payload._buffer, e.payload._length);
        if (!m.payload) why = "message #" + std::to_string(e.seq) + " does not decode";
      }
      if (!why.empty()) {
        // A stranger's sample is dropped; a gap or a breach in our own flow is fatal, since
        // nothing can repair it.
        const bool stranger = e.topology_id != topology_ || e.source_id != in.source_id;
        if (stranger) {
          reject_stranger(in, e.topology_id != topology_);
          continue;
        }
        {
          std::lock_guard<std::mutex> lock(mu_);
          ++stats_.rejected;
        }
        dds_return_loan(in.reader, samples, n);
        return fail("node '" + node_ + "': flow '" + in.flow->name + "' from '" + in.flow->source +
                    "': " + why);
      }
      m.t = e.t;
      m.next = e.next;
      m.seq = e.seq;
      in.buffer.push_back(std::move(m));
      in.expected_t = e.next;
      ++in.received;
      arrived = true;
    }
    if (n > 0) dds_return_loan(in.reader, samples, n);
    if (n < kMaxTakePerCall) break;
  }
  if (!arrived) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.max_buffered = std::max<std::uint64_t>(stats_.max_buffered, in.buffer.size());
  }
  if (in.credit_due()) send_credit(in);
}

void DdsTransport::reject_stranger(const InFlow& in, bool other_topology) {
  std::lock_guard<std::mutex> lock(mu_);
  ++stats_.rejected;
  const int logged = ++reject_logged_[in.flow->name + (other_topology ? ": topology" : ": source")];
  if (logged > kMaxLoggedRejects) return;
  log_line("dsaam[dds] node " + node_ + ": rejected a sample on '" + in.flow->name + "': " +
           (other_topology
                ? "a message of another topology (another run on DDS domain " +
                      std::to_string(opt_.domain) + "?)"
                : "a message from an unknown source (not node '" + in.flow->source + "')") +
           (logged == kMaxLoggedRejects ? " (further such rejections not logged)" : ""));
}

void DdsTransport::send_credit(InFlow& in) {
  dsaam_dds_Credit c{};
  c.topology_id = topology_;
  c.sink = const_cast<char*>(node_.c_str());
  c.flow = const_cast<char*>(in.flow->name.c_str());
  c.consumed = in.consumed;
  const dds_return_t rc = dds_write(credit_writers_.at(in.flow->source), &c);
  if (rc != DDS_RETCODE_OK)
    return fail("node '" + node_ + "': writing a credit of flow '" + in.flow->name +
                "' failed: " + retcode(rc));
  in.credited = in.consumed;
  std::lock_guard<std::mutex> lock(mu_);
  ++stats_.credits_sent;
}

void DdsTransport::take_credits() {
  if (credit_reader_ == 0) return;
  void* samples[kMaxTakePerCall] = {};
  dds_sample_info_t infos[kMaxTakePerCall];
  std::uint64_t taken = 0;
  for (;;) {
    const dds_return_t n =
        dds_take(credit_reader_, samples, infos, kMaxTakePerCall, kMaxTakePerCall);
    if (n <= 0) break;
    for (dds_return_t k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const auto& c = *static_cast<const dsaam_dds_Credit*>(samples[k]);
      if (c.topology_id != topology_) continue;  // another run's
      const auto it = outs_.find(c.flow);
      if (it == outs_.end()) continue;
      OutFlow& o = *it->second;
      for (std::size_t s = 0; s < o.flow->sinks.size(); ++s)
        if (o.flow->sinks[s].node == c.sink) {
          if (c.consumed > o.sent) {
            dds_return_loan(credit_reader_, samples, n);
            return fail("node '" + node_ + "': sink '" + c.sink + "' of flow '" + c.flow +
                        "' claims to have consumed " + std::to_string(c.consumed) + " of " +
                        std::to_string(o.sent) + " sent");
          }
          o.consumed[s] = std::max(o.consumed[s], static_cast<std::int64_t>(c.consumed));
        }
      ++taken;
    }
    dds_return_loan(credit_reader_, samples, n);
    if (n < kMaxTakePerCall) break;
  }
  if (taken == 0) return;
  std::lock_guard<std::mutex> lock(mu_);
  stats_.credits_received += taken;
}

void DdsTransport::write_presence(Phase phase, const std::string& reason) {
  dsaam_dds_Presence p{};
  p.node = const_cast<char*>(node_.c_str());
  p.topology_id = topology_;
  p.phase = static_cast<std::uint8_t>(phase);
  p.utime = time_.load();
  p.reason = const_cast<char*>(reason.c_str());
  dds_write(presence_writer_, &p);  // a lost one is repeated a period later
}

void DdsTransport::presence_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(opt_.hello_period_s));
  std::unique_lock<std::mutex> lock(presence_mu_);
  while (!stop_) {
    const Phase ph = phase_.load();
    if (ph != Phase::kAborted) write_presence(ph);  // the abort reason is written by run()
    presence_cv_.wait_for(lock, period, [this] { return stop_; });
  }
}

void DdsTransport::take_presence() {
  void* samples[kMaxTakePerCall] = {};
  dds_sample_info_t infos[kMaxTakePerCall];
  const auto now = Clock::now();
  for (;;) {
    const dds_return_t n =
        dds_take(presence_reader_, samples, infos, kMaxTakePerCall, kMaxTakePerCall);
    if (n <= 0) break;
    for (dds_return_t k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const auto& p = *static_cast<const dsaam_dds_Presence*>(samples[k]);
      const auto it = peers_.find(p.node);
      if (it == peers_.end()) continue;  // another node of the system, or another system
      if (p.phase > static_cast<std::uint8_t>(Phase::kAborted)) continue;  // not ours
      if (p.topology_id != topology_) {
        fail("node '" + node_ + "': peer '" + p.node +
             "' runs a different topology (started from another file or version?)");
        continue;
      }
      Peer& peer = it->second;
      peer.seen = true;
      peer.phase = std::max(peer.phase, static_cast<Phase>(p.phase));
      peer.last_heard = now;
      if (static_cast<Phase>(p.phase) == Phase::kAborted)
        fail("node '" + node_ + "': peer '" + p.node + "' aborted: " + p.reason);
    }
    dds_return_loan(presence_reader_, samples, n);
    if (n < kMaxTakePerCall) break;
  }
}

void DdsTransport::service() {
  take_presence();
  take_credits();
  for (auto& [name, in] : ins_) take_data(*in);
}

bool DdsTransport::matched(std::string* missing) {
  std::vector<std::string> m;
  auto expect = [&](dds_entity_t e, bool reader, const std::vector<std::string>& nodes,
                    const std::string& what) {
    const std::set<std::string> tags = matched_tags(e, reader);
    for (const auto& n : nodes)
      if (tags.count(endpoint_tag(n, topology_)) == 0) m.push_back(what + " of node '" + n + "'");
  };
  for (auto& [name, o] : outs_) {
    std::vector<std::string> sinks;
    for (const auto& k : o->flow->sinks) sinks.push_back(k.node);
    expect(o->writer, false, sinks, "the reader of flow '" + name + "'");
  }
  for (auto& [name, i] : ins_)
    expect(i->reader, true, {i->flow->source}, "the writer of flow '" + name + "'");
  for (auto& [source, w] : credit_writers_) expect(w, false, {source}, "the credit reader");
  if (credit_reader_ != 0) expect(credit_reader_, true, credit_sinks_, "the credit writer");
  if (missing) {
    missing->clear();
    for (const auto& x : m) *missing += (missing->empty() ? "" : ", ") + x;
  }
  return m.empty();
}

void DdsTransport::check_peers(Clock::time_point now) {
  const auto timeout = std::chrono::duration<double>(opt_.peer_timeout_s);
  std::vector<std::string> dead;
  for (const auto& [name, p] : peers_)
    if (p.seen && p.phase < Phase::kDone && now - p.last_heard > timeout) dead.push_back(name);
  if (!dead.empty())
    fail("node '" + node_ + "': no word from node " + list(dead) + " for " +
         seconds(opt_.peer_timeout_s) + " s (it stopped or died)");
}

bool DdsTransport::delivered_all() {
  for (auto& [name, o] : outs_)
    if (dds_wait_for_acks(o->writer, 0) != DDS_RETCODE_OK) return false;
  return true;
}

bool DdsTransport::sources_done() {
  for (const auto& p : source_peers_)
    if (peers_[p].phase < Phase::kDone) return false;
  return true;
}

void DdsTransport::run(Node& node) {
  Signal& sig = node.signal();
  signal_ = &sig;
  const auto t0 = Clock::now();
  const auto start_timeout = std::chrono::duration<double>(opt_.start_timeout_s);
  // Sleeps until a reader has something or `slice` passed.
  auto wait = [&](auto slice, auto&& done) {
    const std::uint32_t e = sig.prepare_wait();
    if (done()) return sig.cancel_wait();
    sig.commit_wait_for(e, slice);
  };
  try {
    // Start barrier: our endpoints matched, then every peer's. Data is taken too: only a
    // stranger's can arrive now (rejected), and a reader whose cache is full of it would
    // hold up Cyclone's delivery of everything else to this process, presence included.
    for (;;) {
      check();
      service();
      std::string unmatched;
      if (phase_ == Phase::kWaiting && matched(&unmatched)) {
        phase_ = Phase::kMatched;
        write_presence(phase_);
      }
      std::vector<std::string> absent, waiting;
      for (const auto& [name, p] : peers_) {
        if (!p.seen)
          absent.push_back(name);
        else if (p.phase < Phase::kMatched)
          waiting.push_back(name);
      }
      if (phase_ == Phase::kMatched && absent.empty() && waiting.empty()) break;
      if (Clock::now() - t0 > start_timeout) {
        std::string why = "node '" + node_ + "': ";
        if (!absent.empty())
          why += "node " + list(absent) + " did not appear within " +
                 seconds(opt_.start_timeout_s) + " s on DDS domain " + std::to_string(opt_.domain);
        else if (!waiting.empty())
          why += "node " + list(waiting) + " appeared but did not match its readers and " +
                 "writers within " + seconds(opt_.start_timeout_s) + " s";
        else
          why +=
              "its " + unmatched + " did not match within " + seconds(opt_.start_timeout_s) + " s";
        throw std::runtime_error(why);
      }
      wait(std::chrono::milliseconds(5), [] { return false; });
    }
    phase_ = Phase::kRunning;
    write_presence(phase_);
    for (auto& [name, p] : peers_) p.last_heard = Clock::now();  // liveness starts now
    for (;;) {
      check();
      if (node.run() == RunStatus::kFinished) break;
      time_ = node.time();
      for (;;) {
        service();
        check();
        const auto now = Clock::now();
        check_peers(now);
        check();
        if (node.ready()) break;
        wait(kWaitSlice, [&] { return node.ready(); });
      }
    }
    time_ = node.time();
    // Stay until every sink has everything we sent and every source has finished (they may
    // still need our credits).
    for (;;) {
      check();
      service();
      check_peers(Clock::now());
      const bool delivered = delivered_all();
      if (delivered && phase_ != Phase::kDone) {
        phase_ = Phase::kDone;
        write_presence(phase_);
      }
      if (delivered && sources_done()) break;
      wait(kWaitSlice, [] { return false; });
    }
    phase_ = Phase::kDone;
    write_presence(phase_);
    for (auto& [name, o] : outs_) dds_wait_for_acks(o->writer, DDS_SECS(1));
    dds_wait_for_acks(presence_writer_, DDS_MSECS(200));
  } catch (const std::exception& e) {
    std::string why = e.what();
    const std::string blocked = node.blocked_on();
    if (!blocked.empty()) why += "; node '" + node_ + "' was waiting for " + blocked;
    phase_ = Phase::kAborted;
    write_presence(Phase::kAborted, why);
    dds_wait_for_acks(presence_writer_, DDS_MSECS(200));
    throw std::runtime_error(why);
  }
}

DdsStats DdsTransport::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

}  // namespace dsaam::dds
