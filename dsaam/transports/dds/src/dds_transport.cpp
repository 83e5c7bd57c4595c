// SPDX-License-Identifier: MIT
#include "dsaam/dds/dds_transport.hpp"

#include <algorithm>
#include <memory>
#include <set>
#include <stdexcept>

#include "dds_entities.hpp"
#include "dsaam_dds.h"

namespace dsaam::dds {

namespace {

constexpr const char* kPresenceTopic = "dsaam_presence";

PeerMedium dds_medium(const DdsOptions& o) {
  PeerMedium m;
  m.name = "dds";
  m.sample = "a sample";
  m.matches = true;
  m.credits = CreditPolicy::kHalfBuffer;
  // A blocked node looks at presence and timers this often; data and credits wake it at
  // once (reader listeners notify its signal).
  m.wait_slice = std::chrono::milliseconds(2);
  m.barrier_slice = std::chrono::milliseconds(5);
  m.absent_where = " on DDS domain " + std::to_string(o.domain);
  m.unmatched_peer = "did not match its readers and writers";
  m.other_topology =
      "a message of another topology (another run on DDS domain " + std::to_string(o.domain) + "?)";
  m.unknown_source = "a message from an unknown source";
  m.credit_word = "its credit";
  return m;
}

}  // namespace

DdsTransport::DdsTransport(std::string node, DdsOptions options)
    : PeerTransport(std::move(node), options.peer, dds_medium(options)), opt_(std::move(options)) {
  const std::string config = cyclone_config(opt_);
  domain_ = dds_create_domain(static_cast<dds_domainid_t>(opt_.domain), config.c_str());
  if (domain_ < 0)
    throw std::runtime_error("node '" + this->node() + "': cannot create DDS domain " +
                             std::to_string(opt_.domain) + " on interface(s) " +
                             list(opt_.interfaces) + ": " + retcode(domain_) +
                             " (is the interface up? is the domain already in use here?)");
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(opt_.domain), nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t rc = participant_;
    dds_delete(domain_);  // the destructor does not run for a throwing constructor
    throw std::runtime_error("node '" + this->node() +
                             "': cannot create a DDS participant: " + retcode(rc));
  }
}

DdsTransport::~DdsTransport() {
  stop_presence();
  // Deleting the domain deletes every entity in it (and its listeners, synchronously).
  dds_delete(domain_);
}

void DdsTransport::open_channels(const Topology&) {
  // Every reader wakes the node's thread when a sample arrives (on Cyclone's thread).
  const std::unique_ptr<dds_listener_t, void (*)(dds_listener_t*)> listener(
      dds_create_listener(this), &dds_delete_listener);
  dds_listener_t* wake = listener.get();
  dds_lset_data_available(
      wake, [](dds_entity_t, void* self) { static_cast<DdsTransport*>(self)->notify(); });
  const std::string who = "node '" + node() + "': ";
  const std::string tag = endpoint_tag(node(), topology_id());
  auto topic = [&](const dds_topic_descriptor_t* type, const std::string& name,
                   const std::string& what) {
    return must(dds_create_topic(participant_, type, name.c_str(), nullptr, nullptr),
                who + "cannot create " + what);
  };
  writers_.resize(outputs().size());
  for (auto& [name, out] : outputs())
    writers_[out.index] =
        endpoint(participant_,
                 topic(&dsaam_dds_Envelope_desc, topic_name("dsaam_flow_", name),
                       "the topic of flow '" + name + "'"),
                 // The credits keep at most `queue` messages per sink in flight: the writer's
                 // history never holds more than the largest sink queue (unlimited here, not to
                 // second-guess Cyclone's own accounting of unacknowledged samples).
                 false, DDS_LENGTH_UNLIMITED, tag, nullptr,
                 who + "cannot create the writer of flow '" + name + "'");
  readers_.resize(inputs().size());  // the topic filters hold their addresses
  for (auto& [name, in] : inputs()) {
    Reader& r = readers_[in.index];
    r.transport = this;
    r.in = &in;
    const dds_entity_t t = topic(&dsaam_dds_Envelope_desc, topic_name("dsaam_flow_", name),
                                 "the topic of flow '" + name + "'");
    // Only the source's samples enter the reader's cache: a stranger's samples (another
    // run, a tool) are dropped before they could take the room of the source's, which the
    // source's credit counts on. The filter runs on Cyclone's receive thread.
    dds_topic_filter filter{};
    filter.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
    filter.f.sample_arg = [](const void* sample, void* arg) {
      const auto& e = *static_cast<const dsaam_dds_Envelope*>(sample);
      const auto& reader = *static_cast<const Reader*>(arg);
      return reader.transport->admit(*reader.in, e.topology_id, e.source_id);
    };
    filter.arg = &r;
    must(dds_set_topic_filter_extended(t, &filter),
         who + "cannot filter the topic of flow '" + name + "'");
    r.entity = endpoint(participant_, t, true, static_cast<std::int32_t>(in.queue), tag, wake,
                        who + "cannot create the reader of flow '" + name + "'");
    const std::string& source = in.flow->source;
    if (credit_writers_.count(source) == 0)
      credit_writers_[source] = endpoint(
          participant_,
          topic(&dsaam_dds_Credit_desc, topic_name("dsaam_credit_", source),
                "the credit topic of node '" + source + "'"),
          false, DDS_LENGTH_UNLIMITED, tag, nullptr, who + "cannot create a credit writer");
  }
  if (!outputs().empty())
    credit_reader_ = endpoint(
        participant_,
        topic(&dsaam_dds_Credit_desc, topic_name("dsaam_credit_", node()), "its credit topic"),
        true, DDS_LENGTH_UNLIMITED, tag, wake, who + "cannot create its credit reader");
  // Presence: one instance per node, the latest sample only.
  const dds_entity_t pt = topic(&dsaam_dds_Presence_desc, kPresenceTopic, "the presence topic");
  dds_qos_t* pq = dds_create_qos();
  dds_qset_reliability(pq, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(pq, DDS_HISTORY_KEEP_LAST, 1);
  presence_writer_ =
      must(dds_create_writer(participant_, pt, pq, nullptr), who + "cannot create presence writer");
  presence_reader_ =
      must(dds_create_reader(participant_, pt, pq, wake), who + "cannot create presence reader");
  dds_delete_qos(pq);
}

void DdsTransport::send(PeerOutput& out, const Message& m) {
  buf_.clear();
  out.flow->codec->encode(m.payload.get(), buf_);
  dsaam_dds_Envelope e{};
  e.t = m.t;
  e.next = m.next;
  e.seq = m.seq;
  e.source_id = node_id();
  e.topology_id = topology_id();
  e.payload._buffer = buf_.data();
  e.payload._length = static_cast<std::uint32_t>(buf_.size());
  e.payload._maximum = e.payload._length;
  e.payload._release = false;
  const dds_return_t rc = dds_write(writers_[out.index], &e);
  if (rc != DDS_RETCODE_OK)
    throw std::runtime_error("node '" + node() + "': writing flow '" + out.flow->name + "' #" +
                             std::to_string(m.seq) + " failed: " + retcode(rc));
}

void DdsTransport::take_data(PeerInput& in) {
  const dds_return_t rc =
      take_all<dsaam_dds_Envelope>(readers_[in.index].entity, [&](const dsaam_dds_Envelope& e) {
        // A stranger's sample is dropped (the filter lets none through, but for a race at
        // its creation); a gap or a breach in our own flow is fatal.
        return !admit(in, e.topology_id, e.source_id) ||
               deliver(in, e.t, e.next, e.seq, e.payload._buffer, e.payload._length);
      });
  if (rc < 0) fail("node '" + node() + "': taking flow '" + in.flow->name + "': " + retcode(rc));
}

void DdsTransport::send_credit(PeerInput& in) {
  dsaam_dds_Credit c{};
  c.topology_id = topology_id();
  c.sink = const_cast<char*>(node().c_str());
  c.flow = const_cast<char*>(in.flow->name.c_str());
  c.consumed = in.consumed;
  c.request = in.request;
  const dds_return_t rc = dds_write(credit_writers_.at(in.flow->source), &c);
  if (rc != DDS_RETCODE_OK)
    return fail("node '" + node() + "': writing a credit of flow '" + in.flow->name +
                "' failed: " + retcode(rc));
  in.credited = in.consumed;
  ++credits_sent_;
}

void DdsTransport::take_credits() {
  if (credit_reader_ == 0) return;
  take_all<dsaam_dds_Credit>(credit_reader_, [&](const dsaam_dds_Credit& c) {
    if (c.topology_id != topology_id()) return true;  // another run's
    PeerOutput* o = output(c.flow);
    if (!o) return true;
    ++credits_received_;
    const std::size_t s = o->sink(c.sink);
    if (s == o->flow->sinks.size()) return true;
    if (c.consumed > o->sent) {
      fail("node '" + node() + "': sink '" + c.sink + "' of flow '" + c.flow +
           "' claims to have consumed " + std::to_string(c.consumed) + " of " +
           std::to_string(o->sent) + " sent");
      return false;
    }
    o->consumed[s] = std::max(o->consumed[s], static_cast<std::int64_t>(c.consumed));
    on_request(*o, s, c.request);
    return true;
  });
}

void DdsTransport::announce(PeerPhase phase, Time t, const std::string& reason) {
  dsaam_dds_Presence p{};
  p.node = const_cast<char*>(node().c_str());
  p.topology_id = topology_id();
  p.phase = static_cast<std::uint8_t>(phase);
  p.utime = t;
  p.reason = const_cast<char*>(reason.c_str());
  dds_write(presence_writer_, &p);  // a lost one is repeated a period later
}

void DdsTransport::take_presence() {
  take_all<dsaam_dds_Presence>(presence_reader_, [&](const dsaam_dds_Presence& p) {
    if (p.phase <= static_cast<std::uint8_t>(PeerPhase::kAborted))  // else not ours
      on_presence(p.node, p.topology_id, static_cast<PeerPhase>(p.phase), p.reason);
    return true;
  });
}

void DdsTransport::poll(Clock::duration timeout, const std::function<bool()>& done) {
  // Data is taken before the start too: only a stranger's can arrive then (rejected), and a
  // reader whose cache is full of it would hold up Cyclone's delivery of everything else to
  // this process, presence included.
  take_presence();
  take_credits();
  for (auto& [name, in] : inputs()) take_data(in);
  Signal* sig = signal();
  if (timeout <= Clock::duration::zero() || !sig) return;
  const std::uint32_t e = sig->prepare_wait();
  if (done()) return sig->cancel_wait();
  sig->commit_wait_for(e, timeout);
}

void DdsTransport::refresh(PeerOutput&) {
  take_credits();
}

void DdsTransport::refresh(PeerInput& in) {
  take_data(in);
}

bool DdsTransport::matched(std::string* missing) {
  std::vector<std::string> m;
  auto expect = [&](dds_entity_t e, bool reader, const std::vector<std::string>& nodes,
                    const std::string& what) {
    const std::set<std::string> tags = matched_tags(e, reader);
    for (const auto& n : nodes)
      if (tags.count(endpoint_tag(n, topology_id())) == 0)
        m.push_back(what + " of node '" + n + "'");
  };
  for (const auto& [name, o] : outputs()) {
    std::vector<std::string> sinks;
    for (const auto& k : o.flow->sinks) sinks.push_back(k.node);
    expect(writers_[o.index], false, sinks, "the reader of flow '" + name + "'");
  }
  for (const auto& [name, i] : inputs())
    expect(readers_[i.index].entity, true, {i.flow->source}, "the writer of flow '" + name + "'");
  for (const auto& [source, w] : credit_writers_) expect(w, false, {source}, "the credit reader");
  if (credit_reader_ != 0) expect(credit_reader_, true, sink_nodes(), "the credit writer");
  if (missing) {
    missing->clear();
    for (const auto& x : m) *missing += (missing->empty() ? "" : ", ") + x;
  }
  return m.empty();
}

std::string DdsTransport::unmatched_error(const std::string& missing,
                                          const std::string& within) const {
  return "its " + missing + " did not match " + within;
}

bool DdsTransport::delivered_all() {
  for (const auto& [name, o] : outputs())
    if (dds_wait_for_acks(writers_[o.index], 0) != DDS_RETCODE_OK) return false;
  return true;
}

void DdsTransport::farewell(PeerPhase phase) {
  if (phase == PeerPhase::kDone)
    for (const dds_entity_t w : writers_) dds_wait_for_acks(w, DDS_SECS(1));
  dds_wait_for_acks(presence_writer_, DDS_MSECS(200));
}

DdsStats DdsTransport::stats() const {
  DdsStats s;
  s.data_sent = data_sent();
  s.credits_sent = credits_sent_;
  s.credits_received = credits_received_;
  s.rejected = rejected();
  s.max_buffered = max_buffered();
  return s;
}

std::vector<Counter> DdsTransport::counters() const {
  const DdsStats s = stats();
  return {{"sent", s.data_sent},
          {"credits_sent", s.credits_sent},
          {"credits_received", s.credits_received},
          {"rejected", s.rejected}};
}

std::vector<Counter> DdsTransport::process_counters() const {
  return {{"max_buffered", stats().max_buffered}};
}

}  // namespace dsaam::dds
