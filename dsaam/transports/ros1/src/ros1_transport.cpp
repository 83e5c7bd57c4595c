// SPDX-License-Identifier: MIT
#include "dsaam/ros1/ros1_transport.hpp"

#include <ros/callback_queue.h>
#include <ros/console.h>
#include <ros/ros.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

#include "dsaam/ros1/inbound_envelope.hpp"
#include "dsaam_ros1/Ack.h"
#include "dsaam_ros1/Envelope.h"
#include "dsaam_ros1/Presence.h"

namespace dsaam::ros1 {

namespace {

// After its last condition holds, a node goes on saying its last phase for this many hello
// periods before it leaves, so that the peers waiting for it hear it (roscpp has no flush).
constexpr int kLingerPeriods = 4;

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
  struct Out {                                      // by output index
    ros::Publisher pub;
    ros::Subscriber ack_sub;
    std::multiset<std::string> subscribers;  // ROS node names
    dsaam_ros1::Envelope envelope;           // reused: its payload keeps its capacity
  };
  struct In {  // by input index
    ros::Subscriber sub;
    ros::Publisher ack_pub;
    std::multiset<std::string> ack_subscribers;  // ROS node names
  };
  std::vector<Out> outs;
  std::vector<In> ins;

  std::string node_name(const std::string& dsaam_node) const {
    return ns + "/node_" + ros_name(dsaam_node);
  }
};

namespace {

// Tracks the ROS nodes subscribed to a publisher, by name (roscpp's connect callbacks).
ros::SubscriberStatusCallback track(std::multiset<std::string>& names, bool connect) {
  if (connect)
    return
        [&names](const ros::SingleSubscriberPublisher& p) { names.insert(p.getSubscriberName()); };
  return [&names](const ros::SingleSubscriberPublisher& p) {
    const auto it = names.find(p.getSubscriberName());
    if (it != names.end()) names.erase(it);
  };
}

PeerMedium ros_medium(const RosOptions& o) {
  PeerMedium m;
  m.name = "ros1";
  m.sample = "a message";
  m.matches = true;
  m.credits =
      o.acks == AckPolicy::kHalfBuffer ? CreditPolicy::kHalfBuffer : CreditPolicy::kEveryMessage;
  m.final_credits = true;
  // A blocked node waits this long for a roscpp callback before it looks at presence and
  // timers again; data and acks end the wait at once (they are callbacks).
  m.wait_slice = std::chrono::milliseconds(2);
  m.barrier_slice = std::chrono::milliseconds(5);
  m.unmatched_peer = "was not connected to its peers";
  m.unknown_source = "a message from an unknown source";
  m.credit_word = "its acks";
  m.goodbye = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(kLingerPeriods * o.peer.hello_period_s));
  m.goodbye_repeat = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(o.peer.hello_period_s));
  return m;
}

}  // namespace

RosTransport::RosTransport(std::string node, RosOptions options)
    : PeerTransport(std::move(node), options.peer, ros_medium(options)), opt_(std::move(options)) {
  const std::string& me = this->node();
  if (!valid_namespace(opt_.ns))
    throw std::invalid_argument("ROS namespace '" + opt_.ns +
                                "': expected a letter, then letters, digits or '_'");
  if (ros::isInitialized())
    throw std::runtime_error("node '" + me +
                             "': roscpp is already initialised in this process (one "
                             "RosTransport per process)");
  ros::M_string remappings;
  remappings["__ns"] = "/" + opt_.ns;
  if (!opt_.master_uri.empty()) remappings["__master"] = opt_.master_uri;
  ros::init(remappings, "node_" + ros_name(me),
            ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  // roscpp's INFO lines go to stdout, where the node's result lines are.
  if (ros::console::set_logger_level(ROSCONSOLE_DEFAULT_NAME, ros::console::levels::Warn))
    ros::console::notifyLoggerLevelsChanged();
  master_uri_ = ros::master::getURI();
  if (!ros::master::check())
    throw std::runtime_error("node '" + me + "': no ROS master at " + master_uri_ +
                             " (start roscore, or set ROS_MASTER_URI)");
  medium().absent_where = " (" + where() + ")";
  medium().other_topology = "a message of another topology (another run in " + where() + "?)";
  ros_ = std::make_unique<Ros>();
  ros_->ns = "/" + opt_.ns;
  ros_->nh = std::make_unique<ros::NodeHandle>();
  ros_->nh->setCallbackQueue(&ros_->queue);
}

RosTransport::~RosTransport() {
  stop_presence();
  ros_.reset();  // publishers and subscribers unregister from the master
  ros::shutdown();
}

std::string RosTransport::where() const {
  return "ROS master " + master_uri_ + ", namespace /" + opt_.ns;
}

void RosTransport::open_channels(const Topology&) {
  ros::NodeHandle& nh = *ros_->nh;
  const ros::TransportHints nodelay = ros::TransportHints().tcpNoDelay();
  const std::string& ns = ros_->ns;
  ros_->outs.resize(outputs().size());
  ros_->ins.resize(inputs().size());
  for (auto& [name, out] : outputs()) {
    Ros::Out& o = ros_->outs[out.index];
    // Queue size 0: roscpp's outgoing queue is unbounded (never drops); acks bound it.
    o.pub = nh.advertise<dsaam_ros1::Envelope>(
        ns + "/flow_" + ros_name(name), 0, track(o.subscribers, true), track(o.subscribers, false));
    const boost::function<void(const dsaam_ros1::Ack::ConstPtr&)> on_ack =
        [this, &out](const dsaam_ros1::Ack::ConstPtr& a) {
          ++acks_received_;
          if (a->topology_id != topology_id()) return;  // another run's
          const std::size_t s = out.sink(a->sink);
          if (s == out.flow->sinks.size()) return;
          if (a->consumed > out.sent)
            return fail("node '" + node() + "': sink '" + a->sink + "' of flow '" + out.flow->name +
                        "' claims to have consumed " + std::to_string(a->consumed) + " of " +
                        std::to_string(out.sent) + " sent");
          out.consumed[s] = std::max(out.consumed[s], a->consumed);
          on_request(out, s, a->request);
        };
    o.ack_sub = nh.subscribe<dsaam_ros1::Ack>(ns + "/ack_" + ros_name(name), 0, on_ack,
                                              ros::VoidConstPtr(), nodelay);
  }
  for (auto& [name, in] : inputs()) {
    Ros::In& i = ros_->ins[in.index];
    i.ack_pub = nh.advertise<dsaam_ros1::Ack>(ns + "/ack_" + ros_name(name), 0,
                                              track(i.ack_subscribers, true),
                                              track(i.ack_subscribers, false));
    // The bytes as they came, decoded within them (inbound_envelope.hpp says why).
    const boost::function<void(const boost::shared_ptr<const InboundEnvelope>&)> on_data =
        [this, &in,
         e = dsaam_ros1::Envelope()](const boost::shared_ptr<const InboundEnvelope>& m) mutable {
          std::string error;
          if (!decode_envelope(m->bytes.data(), m->bytes.size(), e, &error)) {
            reject(in.flow->name, error);
            return;
          }
          if (admit(in, e.topology_id, e.source_id))
            deliver(in, e.t, e.next, e.seq, e.payload.data(), e.payload.size());
        };
    i.sub = nh.subscribe<InboundEnvelope>(ns + "/flow_" + ros_name(name), 0, on_data,
                                          ros::VoidConstPtr(), nodelay);
  }
  const std::string presence = ns + "/presence";
  ros_->presence_pub =
      nh.advertise<dsaam_ros1::Presence>(presence, 0, track(ros_->presence_subscribers, true),
                                         track(ros_->presence_subscribers, false));
  const boost::function<void(const dsaam_ros1::Presence::ConstPtr&)> on_presence =
      [this](const dsaam_ros1::Presence::ConstPtr& p) {
        if (p->phase <= static_cast<std::uint8_t>(PeerPhase::kAborted))  // else not ours
          this->on_presence(p->node, p->topology_id, static_cast<PeerPhase>(p->phase), p->reason);
      };
  ros_->presence_sub =
      nh.subscribe<dsaam_ros1::Presence>(presence, 0, on_presence, ros::VoidConstPtr(), nodelay);
}

void RosTransport::send(PeerOutput& out, const Message& m) {
  dsaam_ros1::Envelope& e = ros_->outs[out.index].envelope;
  e.t = m.t;
  e.next = m.next;
  e.seq = m.seq;
  e.source_id = node_id();
  e.topology_id = topology_id();
  e.payload.clear();
  out.flow->codec->encode(m.payload.get(), e.payload);
  ros_->outs[out.index].pub.publish(e);  // serialised now, written by roscpp
}

void RosTransport::send_credit(PeerInput& in) {
  dsaam_ros1::Ack a;
  a.topology_id = topology_id();
  a.sink = node();
  a.consumed = in.consumed;
  a.request = in.request;
  ros_->ins[in.index].ack_pub.publish(a);
  in.credited = in.consumed;
  ++acks_sent_;
}

void RosTransport::check_medium() {
  if (!ros::ok())
    fail("node '" + node() + "': roscpp shut down (another process registered the ROS node " +
         ros_->node_name(node()) + " on " + master_uri_ + "?)");
}

void RosTransport::poll(Clock::duration timeout, const std::function<bool()>&) {
  ros_->queue.callAvailable(ros::WallDuration(std::chrono::duration<double>(timeout).count()));
}

void RosTransport::refresh(PeerOutput&) {
  poll({}, {});
}

void RosTransport::refresh(PeerInput&) {
  poll({}, {});
}

void RosTransport::announce(PeerPhase phase, Time t, const std::string& reason) {
  dsaam_ros1::Presence p;
  p.node = node();
  p.topology_id = topology_id();
  p.phase = static_cast<std::uint8_t>(phase);
  p.utime = t;
  p.reason = reason;
  ros_->presence_pub.publish(p);  // a lost one is repeated a period later
}

bool RosTransport::matched(std::string* missing) {
  std::vector<std::string> m;
  auto expect = [&](const std::multiset<std::string>& subscribers, const std::string& peer,
                    const std::string& what) {
    if (subscribers.count(ros_->node_name(peer)) == 0)
      m.push_back("node '" + peer + "' on " + what);
  };
  for (const auto& [name, o] : outputs())
    for (const auto& s : o.flow->sinks)
      expect(ros_->outs[o.index].subscribers, s.node, "flow '" + name + "'");
  for (const auto& [name, i] : inputs())
    expect(ros_->ins[i.index].ack_subscribers, i.flow->source, "the acks of flow '" + name + "'");
  for (const auto& peer : peers()) expect(ros_->presence_subscribers, peer, "the presence");
  if (missing) {
    missing->clear();
    for (const auto& x : m) *missing += (missing->empty() ? "" : ", ") + x;
  }
  return m.empty();
}

std::string RosTransport::unmatched_error(const std::string& missing,
                                          const std::string& within) const {
  return "not subscribed " + within + ": " + missing;
}

RosStats RosTransport::stats() const {
  RosStats s;
  s.data_sent = data_sent();
  s.acks_sent = acks_sent_;
  s.acks_received = acks_received_;
  s.rejected = rejected();
  s.max_buffered = max_buffered();
  return s;
}

std::vector<Counter> RosTransport::counters() const {
  const RosStats s = stats();
  return {{"sent", s.data_sent},
          {"acks_sent", s.acks_sent},
          {"acks_received", s.acks_received},
          {"rejected", s.rejected}};
}

std::vector<Counter> RosTransport::process_counters() const {
  return {{"max_buffered", stats().max_buffered}};
}

}  // namespace dsaam::ros1
