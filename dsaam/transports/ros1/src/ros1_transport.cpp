// SPDX-License-Identifier: MIT
#include "dsaam/ros1/ros1_transport.hpp"

#include <ros/callback_queue.h>
#include <ros/console.h>
#include <ros/ros.h>

#include <algorithm>
#include <cctype>
#include <deque>
#include <set>
#include <stdexcept>

#include "dsaam/identity.hpp"
#include "dsaam/log.hpp"
#include "dsaam_ros1/Ack.h"
#include "dsaam_ros1/Envelope.h"
#include "dsaam_ros1/Presence.h"

namespace dsaam::ros1 {

using Clock = std::chrono::steady_clock;

namespace {

constexpr int kMaxLoggedRejects = 5;  // per flow and reason
// How long a blocked node waits for a roscpp callback before it looks at presence and
// timers again; data and acks end the wait at once (they are callbacks).
constexpr auto kWaitSlice = std::chrono::milliseconds(2);
// After its last condition holds, a node goes on saying "done" for this many hello periods
// before it leaves, so that the peers waiting for its "done" hear it (roscpp has no flush).
constexpr int kLingerPeriods = 4;

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

std::string seconds(double s) {
  return std::to_string(s).substr(0, 4);
}

bool valid_namespace(const std::string& ns) {
  if (ns.empty() || !std::isalpha(static_cast<unsigned char>(ns[0]))) return false;
  return std::all_of(ns.begin(), ns.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

std::string ros_name(const std::string& name) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) && c < 0x80) {
      out += ch;
    } else {
      out += '_';
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    }
  }
  return out;
}

struct RosTransport::Ros {
  ros::CallbackQueue queue;  // every callback of this process' topics; node thread only
  std::unique_ptr<ros::NodeHandle> nh;
  ros::Publisher presence_pub;
  ros::Subscriber presence_sub;
  std::multiset<std::string> presence_subscribers;  // ROS node names
  std::string ns;                                   // "/<ns>"

  std::string node_name(const std::string& dsaam_node) const {
    return ns + "/node_" + ros_name(dsaam_node);
  }
};

// Tracks the ROS nodes subscribed to a publisher, by name (roscpp's connect callbacks).
static ros::SubscriberStatusCallback track(std::multiset<std::string>& names, bool connect) {
  if (connect)
    return
        [&names](const ros::SingleSubscriberPublisher& p) { names.insert(p.getSubscriberName()); };
  return [&names](const ros::SingleSubscriberPublisher& p) {
    const auto it = names.find(p.getSubscriberName());
    if (it != names.end()) names.erase(it);
  };
}

struct RosTransport::OutFlow {
  const FlowDesc* flow = nullptr;
  ros::Publisher pub;
  ros::Subscriber ack_sub;
  std::multiset<std::string> subscribers;     // ROS node names
  std::vector<std::int64_t> consumed, queue;  // per sink, in flow.sinks order
  std::int64_t sent = 0;
  dsaam_ros1::Envelope envelope;  // reused: its payload keeps its capacity

  bool credit() const {
    for (std::size_t s = 0; s < consumed.size(); ++s)
      if (sent >= consumed[s] + queue[s]) return false;
    return true;
  }
};

struct RosTransport::InFlow {
  const FlowDesc* flow = nullptr;
  ros::Subscriber sub;
  ros::Publisher ack_pub;
  std::multiset<std::string> ack_subscribers;  // ROS node names
  std::int64_t queue = 0;
  std::deque<Message> buffer;  // [consumed, received)
  std::int64_t consumed = 0;
  std::int64_t received = 0;
  std::int64_t credited = 0;  // `consumed` in the last ack sent
  Time expected_t = 0;        // timestamp message #received must carry
  std::uint64_t source_id = 0;

  bool ack_due(AckPolicy policy) const {
    if (consumed == credited) return false;
    if (policy == AckPolicy::kEveryMessage) return true;
    return received - credited >= queue || 2 * (consumed - credited) >= queue;
  }
};

class RosOutputPort final : public OutputPort {
 public:
  RosOutputPort(RosTransport& tr, RosTransport::OutFlow& f) : tr_(tr), f_(f) {}
  bool try_send(const Message& m) override {
    if (!writable()) return false;
    if (static_cast<std::int64_t>(m.seq) != f_.sent)
      throw std::logic_error("ros1 transport: flow '" + f_.flow->name + "' sends #" +
                             std::to_string(m.seq) + " after #" + std::to_string(f_.sent - 1));
    dsaam_ros1::Envelope& e = f_.envelope;
    e.t = m.t;
    e.next = m.next;
    e.seq = m.seq;
    e.source_id = tr_.node_id_;
    e.topology_id = tr_.topology_;
    e.payload.clear();
    f_.flow->codec->encode(m.payload.get(), e.payload);
    f_.pub.publish(e);  // serialised now, written by roscpp
    ++f_.sent;
    ++tr_.stats_.data_sent;
    return true;
  }
  bool writable() override {
    if (!f_.credit()) tr_.service();
    return f_.credit();
  }

 private:
  RosTransport& tr_;
  RosTransport::OutFlow& f_;
};

class RosInputPort final : public InputPort {
 public:
  RosInputPort(RosTransport& tr, RosTransport::InFlow& f) : tr_(tr), f_(f) {}
  const Message* front() override {
    if (f_.buffer.empty()) tr_.service();
    return f_.buffer.empty() ? nullptr : &f_.buffer.front();
  }
  void pop() override {
    f_.buffer.pop_front();
    ++f_.consumed;
    if (f_.ack_due(tr_.opt_.acks)) tr_.send_ack(f_);
  }

 private:
  RosTransport& tr_;
  RosTransport::InFlow& f_;
};

RosTransport::RosTransport(std::string node, RosOptions options)
    : node_(std::move(node)), opt_(std::move(options)), node_id_(hash_name(node_)) {
  if (!valid_namespace(opt_.ns))
    throw std::invalid_argument("ROS namespace '" + opt_.ns +
                                "': expected a letter, then letters, digits or '_'");
  if (!(opt_.start_timeout_s > 0) || !(opt_.peer_timeout_s > 0) || !(opt_.hello_period_s > 0) ||
      opt_.hello_period_s >= opt_.peer_timeout_s)
    throw std::invalid_argument("ROS transport of node '" + node_ +
                                "': timeouts must be > 0 and the hello period below the peer "
                                "timeout (start " +
                                seconds(opt_.start_timeout_s) + " s, peer " +
                                seconds(opt_.peer_timeout_s) + " s, hello " +
                                seconds(opt_.hello_period_s) + " s)");
  if (ros::isInitialized())
    throw std::runtime_error("node '" + node_ +
                             "': roscpp is already initialised in this process (one "
                             "RosTransport per process)");
  ros::M_string remappings;
  remappings["__ns"] = "/" + opt_.ns;
  if (!opt_.master_uri.empty()) remappings["__master"] = opt_.master_uri;
  ros::init(remappings, "node_" + ros_name(node_),
            ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  // roscpp's INFO lines go to stdout, where the node's result lines are.
  if (ros::console::set_logger_level(ROSCONSOLE_DEFAULT_NAME, ros::console::levels::Warn))
    ros::console::notifyLoggerLevelsChanged();
  master_uri_ = ros::master::getURI();
  if (!ros::master::check())
    throw std::runtime_error("node '" + node_ + "': no ROS master at " + master_uri_ +
                             " (start roscore, or set ROS_MASTER_URI)");
  ros_ = std::make_unique<Ros>();
  ros_->ns = "/" + opt_.ns;
  ros_->nh = std::make_unique<ros::NodeHandle>();
  ros_->nh->setCallbackQueue(&ros_->queue);
}

RosTransport::~RosTransport() {
  {
    std::lock_guard<std::mutex> lock(presence_mu_);
    stop_ = true;
  }
  presence_cv_.notify_all();
  if (presence_thread_.joinable()) presence_thread_.join();
  outs_.clear();  // publishers and subscribers unregister from the master
  ins_.clear();
  ros_.reset();
  ros::shutdown();
}

std::string RosTransport::where() const {
  return "ROS master " + master_uri_ + ", namespace /" + opt_.ns;
}

void RosTransport::connect(const Topology& topology) {
  topology_ = topology_id(topology);
  ros::NodeHandle& nh = *ros_->nh;
  const ros::TransportHints nodelay = ros::TransportHints().tcpNoDelay();
  const std::string ns = ros_->ns;
  std::set<std::string> peers;
  for (const FlowDesc& f : topology.flows()) {
    const std::string data_topic = ns + "/flow_" + ros_name(f.name);
    const std::string ack_topic = ns + "/ack_" + ros_name(f.name);
    if (f.source == node_) {
      auto o = std::make_unique<OutFlow>();
      OutFlow& out = *o;
      out.flow = &f;
      for (const auto& s : f.sinks) {
        out.consumed.push_back(0);
        out.queue.push_back(static_cast<std::int64_t>(s.queue));
        peers.insert(s.node);
      }
      // Queue size 0: roscpp's outgoing queue is unbounded (never drops); acks bound it.
      out.pub = nh.advertise<dsaam_ros1::Envelope>(data_topic, 0, track(out.subscribers, true),
                                                   track(out.subscribers, false));
      const boost::function<void(const dsaam_ros1::Ack::ConstPtr&)> on_ack =
          [this, &out](const dsaam_ros1::Ack::ConstPtr& a) {
            ++stats_.acks_received;
            if (a->topology_id != topology_) return;  // another run's
            for (std::size_t s = 0; s < out.flow->sinks.size(); ++s) {
              if (out.flow->sinks[s].node != a->sink) continue;
              if (a->consumed > out.sent)
                return fail("node '" + node_ + "': sink '" + a->sink + "' of flow '" +
                            out.flow->name + "' claims to have consumed " +
                            std::to_string(a->consumed) + " of " + std::to_string(out.sent) +
                            " sent");
              out.consumed[s] = std::max(out.consumed[s], a->consumed);
            }
          };
      out.ack_sub =
          nh.subscribe<dsaam_ros1::Ack>(ack_topic, 0, on_ack, ros::VoidConstPtr(), nodelay);
      outs_[f.name] = std::move(o);
    }
    for (std::size_t k = 0; k < f.sinks.size(); ++k) {
      if (f.sinks[k].node != node_) continue;
      auto i = std::make_unique<InFlow>();
      InFlow& in = *i;
      in.flow = &f;
      in.queue = static_cast<std::int64_t>(f.sinks[k].queue);
      in.expected_t = f.start;
      in.source_id = hash_name(f.source);
      peers.insert(f.source);
      source_peers_.push_back(f.source);
      in.ack_pub = nh.advertise<dsaam_ros1::Ack>(ack_topic, 0, track(in.ack_subscribers, true),
                                                 track(in.ack_subscribers, false));
      const boost::function<void(const dsaam_ros1::Envelope::ConstPtr&)> on_data =
          [this, &in](const dsaam_ros1::Envelope::ConstPtr& e) {
            const bool other_topology = e->topology_id != topology_;
            if (other_topology || e->source_id != in.source_id) {
              ++stats_.rejected;
              const int logged =
                  ++reject_logged_[in.flow->name + (other_topology ? ": topology" : ": source")];
              if (logged <= kMaxLoggedRejects)
                log_line(
                    "dsaam[ros1] node " + node_ + ": rejected a message on '" + in.flow->name +
                    "': " +
                    (other_topology
                         ? "a message of another topology (another run in " + where() + "?)"
                         : "a message from an unknown source (not node '" + in.flow->source +
                               "')") +
                    (logged == kMaxLoggedRejects ? " (further such rejections not logged)" : ""));
              return;
            }
            std::string why;
            if (static_cast<std::int64_t>(e->seq) != in.received)
              why = "message #" + std::to_string(e->seq) + " where #" +
                    std::to_string(in.received) + " was due (lost or duplicated)";
            else if (e->t != in.expected_t || e->next <= e->t)
              why = "message #" + std::to_string(e->seq) + " has t=" + std::to_string(e->t) +
                    ", next=" + std::to_string(e->next) +
                    " but the flow's next timestamp is t=" + std::to_string(in.expected_t) +
                    " (time contract)";
            else if (in.received >= in.consumed + in.queue)
              why = "message #" + std::to_string(e->seq) +
                    " is beyond the sink's buffer (consumed " + std::to_string(in.consumed) +
                    ", queue " + std::to_string(in.queue) + "): the source ignored its acks";
            Message m;
            if (why.empty()) {
              m.payload = in.flow->codec->decode(e->payload.data(), e->payload.size());
              if (!m.payload) why = "message #" + std::to_string(e->seq) + " does not decode";
            }
            if (!why.empty()) {
              // A gap or a breach in our own flow is fatal: nothing can repair it.
              ++stats_.rejected;
              return fail("node '" + node_ + "': flow '" + in.flow->name + "' from '" +
                          in.flow->source + "': " + why);
            }
            m.t = e->t;
            m.next = e->next;
            m.seq = e->seq;
            in.buffer.push_back(std::move(m));
            in.expected_t = e->next;
            ++in.received;
            stats_.max_buffered = std::max<std::uint64_t>(stats_.max_buffered, in.buffer.size());
            if (in.ack_due(opt_.acks)) send_ack(in);
          };
      in.sub =
          nh.subscribe<dsaam_ros1::Envelope>(data_topic, 0, on_data, ros::VoidConstPtr(), nodelay);
      ins_[f.name] = std::move(i);
    }
  }
  for (const auto& p : peers) peers_[p];
  std::sort(source_peers_.begin(), source_peers_.end());
  source_peers_.erase(std::unique(source_peers_.begin(), source_peers_.end()), source_peers_.end());

  const std::string presence = ns + "/presence";
  ros_->presence_pub =
      nh.advertise<dsaam_ros1::Presence>(presence, 0, track(ros_->presence_subscribers, true),
                                         track(ros_->presence_subscribers, false));
  const boost::function<void(const dsaam_ros1::Presence::ConstPtr&)> on_presence =
      [this](const dsaam_ros1::Presence::ConstPtr& p) {
        const auto it = peers_.find(p->node);
        if (it == peers_.end()) return;  // another node of the system
        if (p->phase > static_cast<std::uint8_t>(Phase::kAborted)) return;  // not ours
        if (p->topology_id != topology_)
          return fail("node '" + node_ + "': peer '" + p->node +
                      "' runs a different topology (started from another file or version?)");
        Peer& peer = it->second;
        peer.seen = true;
        peer.phase = std::max(peer.phase, static_cast<Phase>(p->phase));
        peer.last_heard = Clock::now();
        if (static_cast<Phase>(p->phase) == Phase::kAborted)
          fail("node '" + node_ + "': peer '" + p->node + "' aborted: " + p->reason);
      };
  ros_->presence_sub =
      nh.subscribe<dsaam_ros1::Presence>(presence, 0, on_presence, ros::VoidConstPtr(), nodelay);
  presence_thread_ = std::thread([this] { presence_loop(); });
}

std::unique_ptr<OutputPort> RosTransport::open_output(const FlowDesc& flow, Signal&) {
  auto it = outs_.find(flow.name);
  if (it == outs_.end())
    throw std::logic_error("node '" + node_ + "' is not the source of flow '" + flow.name + "'");
  return std::make_unique<RosOutputPort>(*this, *it->second);
}

std::unique_ptr<InputPort> RosTransport::open_input(const FlowDesc& flow, std::size_t, Signal&) {
  auto it = ins_.find(flow.name);
  if (it == ins_.end())
    throw std::logic_error("node '" + node_ + "' is not a sink of flow '" + flow.name + "'");
  return std::make_unique<RosInputPort>(*this, *it->second);
}

void RosTransport::fail(const std::string& what) {
  if (error_.empty()) error_ = what;
}

void RosTransport::check() {
  if (error_.empty() && !ros::ok())
    error_ = "node '" + node_ + "': roscpp shut down (another process registered the ROS node " +
             ros_->node_name(node_) + " on " + master_uri_ + "?)";
  if (!error_.empty()) throw std::runtime_error(error_);
}

void RosTransport::send_ack(InFlow& in) {
  dsaam_ros1::Ack a;
  a.topology_id = topology_;
  a.sink = node_;
  a.consumed = in.consumed;
  in.ack_pub.publish(a);
  in.credited = in.consumed;
  ++stats_.acks_sent;
}

void RosTransport::service(std::chrono::microseconds timeout) {
  ros_->queue.callAvailable(ros::WallDuration(static_cast<double>(timeout.count()) * 1e-6));
}

void RosTransport::publish_presence(Phase phase, const std::string& reason) {
  dsaam_ros1::Presence p;
  p.node = node_;
  p.topology_id = topology_;
  p.phase = static_cast<std::uint8_t>(phase);
  p.utime = time_.load();
  p.reason = reason;
  ros_->presence_pub.publish(p);  // a lost one is repeated a period later
}

void RosTransport::presence_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(opt_.hello_period_s));
  std::unique_lock<std::mutex> lock(presence_mu_);
  while (!stop_) {
    const Phase ph = phase_.load();
    if (ph != Phase::kAborted) publish_presence(ph);  // the abort reason is sent by run()
    presence_cv_.wait_for(lock, period, [this] { return stop_; });
  }
}

bool RosTransport::matched(std::string* missing) const {
  std::vector<std::string> m;
  auto expect = [&](const std::multiset<std::string>& subscribers, const std::string& peer,
                    const std::string& what) {
    if (subscribers.count(ros_->node_name(peer)) == 0)
      m.push_back("node '" + peer + "' on " + what);
  };
  for (const auto& [name, o] : outs_)
    for (const auto& s : o->flow->sinks) expect(o->subscribers, s.node, "flow '" + name + "'");
  for (const auto& [name, i] : ins_)
    expect(i->ack_subscribers, i->flow->source, "the acks of flow '" + name + "'");
  for (const auto& [name, p] : peers_) expect(ros_->presence_subscribers, name, "the presence");
  if (missing) {
    missing->clear();
    for (const auto& x : m) *missing += (missing->empty() ? "" : ", ") + x;
  }
  return m.empty();
}

void RosTransport::check_peers(Clock::time_point now) {
  const auto timeout = std::chrono::duration<double>(opt_.peer_timeout_s);
  std::vector<std::string> dead;
  for (const auto& [name, p] : peers_)
    if (p.seen && p.phase < Phase::kDone && now - p.last_heard > timeout) dead.push_back(name);
  if (!dead.empty())
    fail("node '" + node_ + "': no word from node " + list(dead) + " for " +
         seconds(opt_.peer_timeout_s) + " s (it stopped or died)");
}

bool RosTransport::delivered_all() const {
  for (const auto& [name, o] : outs_)
    for (const std::int64_t c : o->consumed)
      if (c < o->sent) return false;
  return true;
}

bool RosTransport::sources_done() {
  for (const auto& p : source_peers_)
    if (peers_[p].phase < Phase::kDone) return false;
  return true;
}

void RosTransport::run(Node& node) {
  const auto t0 = Clock::now();
  const auto start_timeout = std::chrono::duration<double>(opt_.start_timeout_s);
  try {
    // Start barrier: every peer subscribed to our topics, then every peer says so.
    for (;;) {
      check();
      std::string unconnected;
      if (phase_ == Phase::kWaiting && matched(&unconnected)) {
        phase_ = Phase::kMatched;
        publish_presence(phase_);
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
                 seconds(opt_.start_timeout_s) + " s (" + where() + ")";
        else if (!waiting.empty())
          why += "node " + list(waiting) + " appeared but was not connected to its peers within " +
                 seconds(opt_.start_timeout_s) + " s";
        else
          why += "not subscribed within " + seconds(opt_.start_timeout_s) + " s: " + unconnected;
        throw std::runtime_error(why);
      }
      service(std::chrono::milliseconds(5));
    }
    phase_ = Phase::kRunning;
    publish_presence(phase_);
    for (auto& [name, p] : peers_) p.last_heard = Clock::now();  // liveness starts now
    for (;;) {
      check();
      if (node.run() == RunStatus::kFinished) break;
      time_ = node.time();
      for (;;) {
        check();
        check_peers(Clock::now());
        check();
        if (node.ready()) break;
        service(kWaitSlice);
      }
    }
    time_ = node.time();
    // What we consumed last may not have met the ack rule: our sources need all of it.
    for (auto& [name, in] : ins_)
      if (in->consumed > in->credited) send_ack(*in);
    // Stay until every sink has consumed everything we sent and every source has finished
    // (they may still need our acks).
    for (;;) {
      check();
      check_peers(Clock::now());
      check();
      const bool delivered = delivered_all();
      if (delivered && phase_ != Phase::kDone) {
        phase_ = Phase::kDone;
        publish_presence(phase_);
      }
      if (delivered && sources_done()) break;
      service(kWaitSlice);
    }
    const auto linger = std::chrono::duration<double>(kLingerPeriods * opt_.hello_period_s);
    for (const auto t1 = Clock::now(); Clock::now() - t1 < linger;) service(kWaitSlice);
  } catch (const std::exception& e) {
    std::string why = e.what();
    const std::string blocked = node.blocked_on();
    if (!blocked.empty()) why += "; node '" + node_ + "' was waiting for " + blocked;
    phase_ = Phase::kAborted;
    const auto linger = std::chrono::duration<double>(kLingerPeriods * opt_.hello_period_s);
    for (const auto t1 = Clock::now(); Clock::now() - t1 < linger;) {
      publish_presence(Phase::kAborted, why);
      std::this_thread::sleep_for(std::chrono::duration<double>(opt_.hello_period_s));
    }
    throw std::runtime_error(why);
  }
}

}  // namespace dsaam::ros1
