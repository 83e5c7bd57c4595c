// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "dsaam/message.hpp"
#include "dsaam/node.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/peer_options.hpp"
#include "dsaam/signal.hpp"
#include "dsaam/timing.hpp"
#include "dsaam/topology.hpp"
#include "dsaam/transport.hpp"

namespace dsaam {

/// A node's phase in a run of one node per process, as its presence announces it.
enum class PeerPhase : std::uint8_t {
  kWaiting = 0,  ///< its endpoints exist; waiting for them to match its peers'
  kMatched = 1,  ///< every endpoint of its flows is matched with its peers' ones
  kRunning = 2,  ///< running
  kDone = 3,     ///< every event before the stop time done, everything sent delivered
  kAborted = 4,  ///< stopped on an error (the presence says why)
};

/// When a sink tells its source how many messages it has consumed (a credit). Any policy
/// keeps the same bound (at most the sink's buffer emitted and not consumed); they differ in
/// how many credits cross the medium and how soon a source may go on.
enum class CreditPolicy {
  /// When the source may be blocked on it: it has received everything the last credit
  /// allowed.
  kWhenBlocked,
  /// Also when half the buffer is free again, so that the source keeps the buffer filled
  /// while the sink consumes, instead of waiting, message by message, for each credit.
  kHalfBuffer,
  /// After every consumption (thesis 2.5).
  kEveryMessage,
};

/// A figure of a transport for reports: name and value.
using Counter = std::pair<std::string, std::uint64_t>;

/// The source end of a flow in this process: its credit window.
struct PeerOutput {
  const FlowDesc* flow = nullptr;
  std::size_t index = 0;                      ///< rank among this node's outputs (by name)
  std::vector<std::int64_t> consumed, queue;  ///< per sink, in flow->sinks order
  std::int64_t sent = 0;                      ///< messages emitted
  /// Event flows: each sink's latest request (kTimeMax: none), as its credits carry it, and
  /// a count of their changes (OutputPort::request_epoch).
  std::vector<Time> requests;
  std::uint64_t request_epoch = 0;

  /// The rule of backpressure (thesis 2.3, rule 4), the in-process one: message #sent may
  /// go only if every sink will have room for it, i.e. a source never has more than a
  /// sink's buffer emitted and not consumed, wherever those messages are.
  bool open() const;
  /// Index of `node` among the flow's sinks; flow->sinks.size() if it is none of them.
  std::size_t sink(const std::string& node) const;
};

/// The sink end of a flow in this process: its buffer of `queue` messages, #consumed to
/// #consumed + queue - 1. Messages [consumed, received) arrived without a gap and were
/// checked against the time contract; a medium that reorders may hold later ones too.
class PeerInput {
 public:
  PeerInput(const FlowDesc& flow, std::size_t index, std::int64_t queue, std::uint64_t source_id);

  const FlowDesc* flow;
  std::size_t index;          ///< rank among this node's inputs (by name)
  std::int64_t queue;         ///< [messages] the sink's buffer
  std::uint64_t source_id;    ///< hash_name(flow->source)
  std::int64_t consumed = 0;  ///< messages consumed
  std::int64_t received = 0;  ///< messages received without a gap and checked
  std::int64_t credited = 0;  ///< `consumed` in the last credit sent
  Time expected_t = 0;        ///< timestamp message #received must carry (event flows: at
                              ///< least; a grant or a message at t makes it t)
  /// Event flows: the time the sink asks its source to grant (InputPort::request), carried
  /// by every credit of the flow; kTimeMax when it asks nothing.
  Time request = kTimeMax;

  enum class Placed { kHeld, kDuplicate, kBeyond };
  /// Puts message #m.seq into the buffer: kDuplicate if it was received or is held,
  /// kBeyond if the buffer has no room for it (its source ignored the credits).
  Placed place(Message m);
  /// Extends [consumed, received) over the held messages that follow it, checking that
  /// each one carries the flow's next timestamp. One that does not is dropped and
  /// described in `breach` (so that a valid copy may take its place). @return progress.
  bool advance(std::string* breach);
  /// Messages held beyond #received: a gap before them.
  std::size_t ahead() const { return ahead_; }
  /// The oldest unconsumed message, or nullptr.
  const Message* front() const;
  void pop();
  /// True when a credit is due under `policy`; never before the sink consumed something
  /// since the last one.
  bool credit_due(CreditPolicy policy) const;

 private:
  std::size_t slot(std::int64_t seq) const { return static_cast<std::size_t>(seq % queue); }
  std::vector<Message> slots_;  // message #s in slots_[s % queue]
  std::vector<bool> held_;
  std::size_t ahead_ = 0;
};

/// What distinguishes a medium for the runtime: its rules and how its errors read.
struct PeerMedium {
  std::string name;    ///< logs say "dsaam[<name>]"; errors "<name> transport"
  std::string sample;  ///< one received unit in logs: "datagram", "a sample"
  /// A node's endpoints must match its peers' before the start (kWaiting -> kMatched);
  /// otherwise a node is matched once it exists.
  bool matches = false;
  CreditPolicy credits = CreditPolicy::kWhenBlocked;
  /// When the node finishes, each sink sends the credit of what it consumed last (for a
  /// medium whose sources count consumption as delivery).
  bool final_credits = false;
  /// How long a waiting node reads the medium before it looks at its peers and timers.
  std::chrono::microseconds wait_slice{1000};
  std::chrono::microseconds barrier_slice{2000};  ///< likewise, before the start
  std::string absent_where;    ///< after "did not appear within S s": where it was awaited
  std::string unmatched_peer;  ///< "node 'x' appeared but <this> within S s"
  std::string other_topology;  ///< why a message of another run is rejected
  std::string unknown_source;  ///< why a message not from the flow's source is rejected
  std::string credit_word;     ///< "the source ignored <this>"
  /// After its last presence, a node stays this long, reading the medium and repeating its
  /// presence every goodbye_repeat, so that its peers hear it before the process leaves: a
  /// peer waiting for its "done" would otherwise take the silence for a death.
  std::chrono::microseconds goodbye{0}, goodbye_repeat{0};
};

/// DSAAM for one node per process, over any medium (thesis 2.5): the peer table and its
/// phases, the start barrier, liveness, the reject log, the credit windows of outputs and
/// the buffers of inputs, and the run loop. A transport derives from it and adapts its
/// medium: it sends and delivers messages, credits and presence, with its own reliability
/// where the medium needs it (the hooks below).
///
/// Start, stop, liveness. Every node announces its presence every hello_period_s, from
/// connect() to its end. A node starts once it is matched (its endpoints reach its peers')
/// and every peer (source or sink of its flows) has said it is matched too, so no message
/// is sent before both ends of its link exist; a peer missing after start_timeout_s is
/// named in the error. A running peer silent for peer_timeout_s has died; a peer that
/// aborted, or runs another topology, stops this node with an error naming it. A node stays
/// until every sink has received everything it sent and every source has finished (they
/// may still need its credits), then says it is done.
///
/// Identity and synchronous start. Every presence but an abort carries a run note in its
/// reason text (so no medium's wire type changes): the node's RunIdentity, its pacing factor
/// and, in a paced run once it is matched, its proposal for the epoch (the wall time of
/// simulation time 0): the CLOCK_REALTIME instant it became matched plus start_margin_s. A
/// peer of another topology, build, configuration or pacing factor is refused, in that
/// order, with what differs. A paced node waits at the barrier for every node of the
/// topology, not only its peers, and takes the latest proposal as the epoch: that of the last
/// node to become ready. Each proposal is fixed once sent, and no node leaves the barrier
/// before it has heard every one, so all agree on the same value; the margin lets the last
/// node's presence reach every process before the epoch comes.
///
/// Threads: the node's thread runs run(), the ports and every hook but announce() and
/// tick(), which the presence thread calls; reject() and fail() may be called from any
/// thread.
class PeerTransport : public Transport {
 public:
  ~PeerTransport() override;
  PeerTransport(const PeerTransport&) = delete;
  PeerTransport& operator=(const PeerTransport&) = delete;

  /// Builds the peer table, the windows and buffers of this node's flows, opens the
  /// medium's channels and starts announcing presence. @pre `topology` outlives this.
  void connect(const Topology& topology) final;
  std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) final;
  std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                        Signal& signal) final;

  /// Runs `node` (attached to this transport) to the end: start barrier, run, then stay
  /// until every sink has received everything and every source has finished.
  /// @throws std::runtime_error on a missing or dead peer, ContractError, NodeError (as
  ///         runtime_error, with what the node was waiting for).
  void run(Node& node);

  /// The node this process hosts.
  const std::string& node_name() const { return node_; }
  /// The pacer of a paced run, once run() has passed the start barrier; null otherwise.
  const Pacer* pacer() const { return pacer_.get(); }
  /// The timing of `node` (the one this process ran) in a paced run, as one process of
  /// the run reports it: factor, epoch, threshold and the node's figures; factor 0 (and
  /// nothing else) when the run was not paced or has not passed the start barrier.
  TimingStats timing(const Node& node) const;
  /// Figures of this process for the run's report, summed over the processes of a run.
  virtual std::vector<Counter> counters() const = 0;
  /// Figures of this process shown per process.
  virtual std::vector<Counter> process_counters() const = 0;

 protected:
  using Clock = std::chrono::steady_clock;
  PeerTransport(std::string node, PeerOptions options, PeerMedium medium);

  // ---- The medium: what a transport implements.

  /// Creates the channels of this node's flows (outputs(), inputs()), credits and
  /// presence. Called once, by connect().
  virtual void open_channels(const Topology& topology) = 0;
  /// Says this node's presence (presence thread, or node thread at a phase change).
  virtual void announce(PeerPhase phase, Time t, const std::string& reason) = 0;
  /// Sends message #out.sent of `out` to its sinks (its window has room). On an event flow
  /// a message with a null payload is a grant: it travels as a message with an empty
  /// payload (Codec::encode writes nothing for it).
  virtual void send(PeerOutput& out, const Message& m) = 0;
  /// Tells the source of `in` that `in.consumed` messages are consumed, and records it
  /// (in.credited = in.consumed). On an event flow the credit also carries `in.request`,
  /// which the source hands to on_request(): requests travel as credits do.
  virtual void send_credit(PeerInput& in) = 0;
  /// Delivers what arrived, waiting up to `timeout` for something, or until `done`.
  virtual void poll(Clock::duration timeout, const std::function<bool()>& done) = 0;
  /// Timers of a waiting node (repeats, retransmissions); `idle`: how long it has waited.
  virtual void service(Clock::time_point now, Clock::duration idle);
  /// True once every endpoint of this node matches its peers' (media that match);
  /// otherwise `missing` names what does not.
  virtual bool matched(std::string* missing);
  /// The error of an endpoint that did not match `within` the start timeout.
  virtual std::string unmatched_error(const std::string& missing, const std::string& within) const;
  /// True once every sink has received everything this node sent. By default: every sink
  /// has consumed it, by its credits.
  virtual bool delivered_all();
  /// Takes what arrived for a port that has nothing to give (media read on demand).
  virtual void refresh(PeerOutput& out);
  virtual void refresh(PeerInput& in);
  /// After the goodbye of a run that ended in `phase` (kDone or kAborted): what else the
  /// medium needs so that the peers hear it before the process leaves.
  virtual void farewell(PeerPhase phase);
  /// Presence thread: period and work besides presence (e.g. held datagrams).
  virtual Clock::duration tick_period() const;
  virtual void tick();
  /// A medium's own failure (fail() it), checked with every error.
  virtual void check_medium();

  // ---- The runtime: what a medium uses.

  /// A presence heard from `node`.
  void on_presence(const std::string& node, std::uint64_t topology, PeerPhase phase,
                   const std::string& reason);
  /// False, with the message counted and logged as rejected, if it is not of this run or
  /// not from the flow's source. Any thread.
  bool admit(const PeerInput& in, std::uint64_t topology, std::uint64_t source_id);
  /// Message #seq of `in` from a reliable medium that keeps order: a gap, a breach of the
  /// time contract or a source that ignored its credits is fatal (nothing can repair it).
  /// Sends the credit that becomes due. @return false if it failed the node.
  bool deliver(PeerInput& in, Time t, Time next, std::uint64_t seq, const std::uint8_t* payload,
               std::size_t size);
  /// The request of sink `sink` (its index in out.flow->sinks) that a credit of an event
  /// flow carried: the node's thread is woken to answer it. Ignored on other flows.
  void on_request(PeerOutput& out, std::size_t sink, Time request);
  /// Counts and logs (a few times per flow and reason) a refused message. Any thread.
  void reject(const std::string& flow, const std::string& why);
  /// Stops the node with `what` (the first error is kept). Any thread.
  void fail(const std::string& what);
  /// Wakes the node's thread.
  void notify();
  /// Stops announcing: a transport's destructor calls it first, since the presence
  /// thread calls announce() and tick().
  void stop_presence();
  /// Announces this node's presence now.
  void announce_now();

  std::map<std::string, PeerOutput>& outputs() { return outputs_; }
  std::map<std::string, PeerInput>& inputs() { return inputs_; }
  const std::map<std::string, PeerOutput>& outputs() const { return outputs_; }
  const std::map<std::string, PeerInput>& inputs() const { return inputs_; }
  PeerOutput* output(const std::string& flow);
  /// The peers of this node: sources and sinks of its flows, by name.
  std::vector<std::string> peers() const;
  /// The sinks of this node's flows, by name, each once.
  std::vector<std::string> sink_nodes() const;
  const std::string& node() const { return node_; }
  std::uint64_t node_id() const { return node_id_; }
  std::uint64_t topology_id() const { return topology_; }
  PeerMedium& medium() { return medium_; }
  Time time() const { return time_.load(); }
  Signal* signal() const { return signal_.load(); }
  std::uint64_t data_sent() const { return data_sent_.load(); }
  std::uint64_t rejected() const { return rejected_.load(); }
  std::uint64_t max_buffered() const { return max_buffered_.load(); }
  /// "'a', 'b'": node names in errors.
  static std::string list(const std::vector<std::string>& names);
  /// "5.00": seconds in errors.
  static std::string seconds(double s);

 private:
  friend class PeerOutputPort;
  friend class PeerInputPort;
  struct Peer {
    bool seen = false;
    PeerPhase phase = PeerPhase::kWaiting;
    Clock::time_point last_heard;
    std::int64_t epoch_ns = 0;  // [ns, CLOCK_REALTIME] its epoch proposal; 0: not heard
  };

  bool try_send(PeerOutput& out, const Message& m);
  void barrier(Clock::time_point t0);
  void check();
  void check_peers(Clock::time_point now);
  bool sources_done();
  void presence_loop();
  void say_goodbye();
  std::string run_note() const;
  std::int64_t epoch_proposal() const;
  void mark_ready();

  std::string node_;
  PeerOptions options_;
  PeerMedium medium_;
  std::uint64_t node_id_ = 0;
  std::uint64_t topology_ = 0;
  std::map<std::string, PeerOutput> outputs_;
  std::map<std::string, PeerInput> inputs_;
  std::vector<std::string> source_peers_;
  std::atomic<Signal*> signal_{nullptr};
  std::atomic<PeerPhase> phase_{PeerPhase::kWaiting};
  std::atomic<Time> time_{0};
  std::atomic<std::uint64_t> data_sent_{0}, rejected_{0}, max_buffered_{0};
  std::atomic<std::int64_t> ready_ns_{0};  // [ns, CLOCK_REALTIME] when this node was matched
  std::int64_t epoch_ns_ = 0;              // [ns, CLOCK_REALTIME] the agreed epoch
  std::unique_ptr<Pacer> pacer_;

  mutable std::mutex mu_;  // peers_, error_, reason_, reject_logged_
  std::map<std::string, Peer> peers_;
  std::string error_;
  std::string reason_;  // why this node aborted
  std::map<std::string, int> reject_logged_;

  std::mutex presence_mu_;  // with presence_cv_: stops presence_loop
  std::condition_variable presence_cv_;
  bool stop_ = false;
  std::thread presence_thread_;
};

}  // namespace dsaam
