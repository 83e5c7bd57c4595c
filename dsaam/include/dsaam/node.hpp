// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/codec.hpp"
#include "dsaam/error.hpp"
#include "dsaam/message.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/signal.hpp"
#include "dsaam/tap.hpp"
#include "dsaam/time.hpp"
#include "dsaam/timing.hpp"
#include "dsaam/topology.hpp"
#include "dsaam/transport.hpp"

namespace dsaam {

/// Options of an output (a flow this node is the source of).
struct OutputOptions {
  Time start = 0;                         ///< timestamp of the first message
  FlowType type = FlowType::kPrediction;  ///< see FlowType
  std::vector<std::string> sinks;         ///< optional: the sinks you expect; checked
};

/// Options of an input (a flow this node consumes).
struct InputOptions {
  std::size_t queue = 0;  ///< [messages] buffer size; 0 takes the node's default
  /// What to do in a paced run with a message that is not there when the node needs it
  /// (see Node, "Late messages"). Without pacing every input blocks.
  LatePolicy late = LatePolicy::kBlock;
  /// [us of wall time] drop_late: how long after its deadline a message is still awaited.
  std::chrono::microseconds late_tolerance{0};
};

/// Builds the message of timestamp `t` into `msg` and returns the flow's next timestamp
/// (> t). Called exactly once per message, when the message is due.
template <class T>
using Producer = std::function<Time(Time t, T& msg)>;

/// Receives the message of timestamp `t`; `next` is the flow's next timestamp.
template <class T>
using Consumer = std::function<void(const T& msg, Time t, Time next)>;

/// What a node did in one call of Node::run().
enum class RunStatus {
  kBlocked,    ///< waits for a message or for buffer space; see Node::blocked_on()
  kFinished,   ///< every event before the stop time is done
  kOutputDue,  ///< an output declared with publish_manual() is due: call send()
};

/// Handle of an output whose messages the node's own loop sends (publish_manual()).
template <class T>
struct ManualOutput {
  std::size_t index;
};

/// Handle of an event output (publish_event()): its messages are sent with Node::emit().
template <class T>
struct EventOutput {
  std::size_t index;
};

struct RunControl;

/// A DSAAM node (thesis 2.3, 2.4.2): outputs and inputs with their callbacks, and the time
/// management that orders them. Transport-free: an executor attaches it to a transport
/// and runs it.
///
/// Scheduling. Each output has the timestamp S of its next message, each input the
/// timestamp T of its next message to consume. The node always performs the event with
/// the smallest key, where an output has key (S, 0) if it is a prediction flow and (S, 2)
/// if it is an observation flow, and an input has key (T, 1); equal keys go in the order
/// the outputs (resp. inputs) were declared. So, at equal timestamps, prediction outputs
/// are emitted before inputs are consumed, and inputs are consumed before observation
/// outputs are emitted — rules 1-3 of thesis 2.3 with the observation flows of 2.6.2.
/// Rule 4 (no message lost) is the transport's: a full sink buffer blocks the source.
/// Events at or after the stop time are never performed; the node then finishes.
///
/// Pacing (set_pacer(), PacingOptions). In a paced run the node performs no event of
/// timestamp t before the deadline `epoch + t / factor`; the order of events and what the
/// callbacks see do not change, only when they run. Each event's lateness (wall time when
/// performed minus deadline) goes into timing(); a node whose events are more than
/// behind_threshold_s late is named on stderr, at most once per warn_period_s.
///
/// Late messages (InputOptions::late). Under kBlock an input waits for its message, however
/// late. Under kDropLate, in a paced run, when the input's event is due and its message m
/// of timestamp T is not in the buffer by deadline(T) + tolerance, m is skipped: counted as
/// dropped, logged the first time on the flow, discarded (never consumed) when it arrives,
/// and the input's T becomes m's `next`. Until m arrives that next is unknown, so the input
/// stands for messages that may still come in time: it holds back an event e = (t, class)
/// only until every message that would have to be consumed before e is past its deadline
/// plus the tolerance, i.e. until deadline(t - 1) + tolerance (deadline(t) + tolerance for an
/// observation output, which follows the inputs of its own timestamp). The rules of
/// consumption order are kept: a message whose timestamp the node has already passed (it
/// emitted or consumed later, or observed at the same time) is dropped too, never consumed
/// out of order. Buffers stay bounded: the source is never blocked by a skipped message,
/// since it is discarded as soon as it arrives, also after the node's last event (the node
/// finishes once every message before the stop time arrived or was skipped). What is lost
/// is rule 4 and repeatability: a run that drops a message depends on the wall clock. A
/// paced run in which nothing is dropped gives the bits of an unpaced run.
///
/// Event flows (thesis 2.6.2, FlowType::kEvent). An event output is not an event of its
/// node: emit() sends a message from within a callback of the node, with that callback's
/// timestamp t, so the emission takes the key of the callback it happens in. An event input
/// has the key (T, 1) like any input, with T the timestamp of its oldest buffered message;
/// when its buffer is empty, T is the input's horizon h, the source's last grant ("no
/// message before h") or last message, a lower bound of the key of the next message. The
/// node performs an event only when its key is below every such bound, so it consumes in
/// the same order whenever grants arrive. When a horizon holds the node back, the node asks
/// the source (InputPort::request) for the time it needs: that of its next other event (+1
/// if that event goes after the input at equal timestamps), or what a sink of its own event
/// outputs asks of it, if less. A source answers with a grant of g = the timestamp of its
/// next event (horizons of its own event inputs included: it can emit nothing before) as
/// soon as g reaches the request, and with a grant of kTimeMax when it finishes.
/// Paced, an emitted message leaves right after its callback (which ran at its deadline),
/// and grants and requests whenever due: they carry no data, and every event they let a sink
/// perform still waits for its own deadline. An event input always blocks, whatever its late
/// policy: nothing tells its node that a message is coming, so none can be late.
///
/// @code
///   dsaam::Node& b = system.add_node("b");
///   b.subscribe<Pos>("a/pos", [&](const Pos& p, Time t, Time next) { last_a = p; });
///   b.publish<Pos>("b/pos", [&](Time t, Pos& out) { out = step(t); return t + 4; },
///                  dsaam::OutputOptions{/*start=*/0, dsaam::FlowType::kPrediction, {}});
/// @endcode
class Node {
 public:
  /// @param default_queue buffer size of inputs that do not set one (thesis listing 2.1's
  ///        default_qsize).
  explicit Node(std::string name, std::size_t default_queue = 3);
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }

  /// Declares an output flow of payload type T. @throws TopologyError on a duplicate flow.
  template <class T>
  void publish(const std::string& flow, Producer<T> producer, OutputOptions options = {}) {
    add_output(flow, codec_for<T>(), std::move(options),
               [p = std::move(producer)](Time t, std::shared_ptr<const void>& payload) {
                 auto msg = std::make_shared<T>();
                 const Time next = p(t, *msg);
                 payload = std::move(msg);
                 return next;
               });
  }

  /// Declares an output whose messages your own loop sends, as in the thesis' listing 2.2
  /// (setup_publisher, next(), send()). For a node that owns a thread:
  /// @code
  ///   auto pos = node.publish_manual<Pos>("b/pos", options);
  ///   system.start(run_options);            // the other nodes run on their threads
  ///   dsaam::Time t;
  ///   while (node.next(&t)) node.send(pos, simulate_until(t), t + kPeriod);
  ///   system.join();
  /// @endcode
  template <class T>
  ManualOutput<T> publish_manual(const std::string& flow, OutputOptions options = {}) {
    add_output(flow, codec_for<T>(), std::move(options), nullptr);
    return {outputs_.size() - 1};
  }

  /// Blocks, consuming inputs in order (their callbacks run on this thread) and emitting
  /// what is ready, until a manual output is due (returns true, `*t` = its timestamp) or
  /// the node has finished (returns false). Only for a node driven by its own thread
  /// (System::start). @throws NodeError if the simulation was stopped by another node's
  /// error, ContractError, TopologyError if the node has no manual output.
  bool next(Time* t = nullptr);

  /// Sends the due message of `out` (the one next() returned for) with the flow's next
  /// timestamp `next`. The message leaves on the following next().
  /// @throws ContractError if `out` is not the output that is due, or next <= its time.
  template <class T>
  void send(const ManualOutput<T>& out, const T& msg, Time next) {
    stage(out.index, std::make_shared<T>(msg), next);
  }

  /// Declares an event output (FlowType::kEvent; options.type is ignored): a flow whose
  /// messages the node's callbacks send with emit() when they have one, instead of one
  /// message per period. Its sinks advance by the node's grants in between.
  /// @code
  ///   auto kf = slam.publish_event<Keyframe>("slam/keyframe");
  ///   slam.subscribe<Image>("camera/image", [&](const Image& im, Time t, Time) {
  ///     if (auto k = tracker.track(im)) slam.emit(kf, *k);   // timestamp t
  ///   });
  /// @endcode
  template <class T>
  EventOutput<T> publish_event(const std::string& flow, OutputOptions options = {}) {
    options.type = FlowType::kEvent;
    add_output(flow, codec_for<T>(), std::move(options), nullptr);
    return {outputs_.size() - 1};
  }

  /// Emits `msg` on the event output `out` at the timestamp of the callback this is called
  /// from (or of the manual output due, between next() and send()). Any number of emissions
  /// per callback; they leave, in order, before the node's next event.
  /// @throws ContractError outside a callback of this node.
  template <class T>
  void emit(const EventOutput<T>& out, const T& msg) {
    stage_event(out.index, std::make_shared<T>(msg));
  }

  /// Declares an input on `flow` (published by another node) with payload type T.
  /// On an event flow, `next` is t (delta = 0: the next message is at >= t).
  template <class T>
  void subscribe(const std::string& flow, Consumer<T> consumer, InputOptions options = {}) {
    add_input(flow, codec_for<T>(), options, [c = std::move(consumer)](const Message& m) {
      c(*static_cast<const T*>(m.payload.get()), m.t, m.next);
    });
  }

  /// Sets the late policy and tolerance of every input declared so far (e.g. from a command
  /// line, over the workload's own InputOptions). It changes no topology.
  void set_late_policy(LatePolicy policy, std::chrono::microseconds tolerance);

  /// Paces this node's events by `pacer` (see Pacing above), or not when null. Call after
  /// attach() and before the first run(); `pacer` outlives the run. Resets timing().
  void set_pacer(const Pacer* pacer);
  /// The pacer set by set_pacer() (null when not paced): its epoch maps the node's times to
  /// the wall clock, e.g. for a node that speaks to the outside world in wall time.
  const Pacer* pacer() const { return pacer_; }
  /// Lowers the stop time to `t` (never raises it), from any thread: the node performs no
  /// event at or after t and finishes as at its stop time. Only with a t later than every
  /// event the node may have performed: see System::request_stop(), which picks such a t
  /// for every node at once.
  void request_stop(Time t);
  /// The time of the last event the node performed (0 before the first), from any thread.
  Time reached() const { return reached_.load(std::memory_order_acquire); }
  /// The node's timing in a paced run (empty flows otherwise).
  const NodeTiming& timing() const { return timing_; }
  /// When a blocked node becomes ready by the clock alone (a deadline, or the end of a
  /// drop_late input's tolerance); time_point::max() when only a message or buffer space
  /// can unblock it. Executors sleep until then (Pacer::sleep_until) or until signalled.
  Pacer::Clock::time_point wake_time() const { return wake_; }
  /// True when the node waits for the deadline of its next event, and for nothing else.
  bool waits_for_clock() const { return blocked_.clock; }

  /// Hands every message this node emits on its output `flow` to `tap` as well (a passive
  /// observer; see Tap). @throws TopologyError if the node does not publish `flow`.
  void add_tap(const std::string& flow, Tap& tap);
  /// True if this node publishes `flow`.
  bool publishes(const std::string& flow) const;

  /// Declares this node's flows into `builder`.
  void declare(TopologyBuilder& builder) const;

  /// Opens this node's ports on `transport` and sets the stop time. Called once.
  /// @pre transport.connect(topology) was called with a topology containing this node.
  void attach(const Topology& topology, Transport& transport, Time stop);

  /// Performs events until the node blocks or finishes. Never waits.
  /// @throws ContractError on a breach of the time contract, NodeError if a callback throws.
  RunStatus run();
  /// True when the event the node is blocked on can now make progress.
  bool ready();
  /// The node's signal: transports notify it when a port becomes readable or writable.
  Signal& signal() { return signal_; }

  /// What the node waits for, e.g. "input 'a/pos' at t=12" (empty when not blocked).
  std::string blocked_on() const;
  /// Timestamp of the last event performed (or the start, before any).
  Time time() const { return time_; }
  std::uint64_t consumed() const { return consumed_; }
  std::uint64_t emitted() const { return emitted_; }
  /// Messages skipped by drop_late inputs.
  std::uint64_t dropped() const { return dropped_; }
  /// Grants this node sent on its event outputs, and requests it made on its event inputs.
  std::uint64_t grants() const { return grants_; }
  std::uint64_t requests() const { return requests_; }
  /// Everything the node did: consumptions, emissions, skipped messages, grants and
  /// requests (an executor's measure of progress).
  std::uint64_t progress() const { return consumed_ + emitted_ + dropped_ + grants_ + requests_; }
  /// [entries] messages emitted times their number of sinks.
  std::uint64_t queue_entries() const { return queue_entries_; }
  bool finished() const { return finished_; }
  /// True if the node has outputs declared with publish_manual().
  bool manual() const;
  /// Set by System::start() for a manual node: how next() waits, and the run's stop flag.
  void set_control(RunControl* control) { control_ = control; }

 private:
  using ProduceFn = std::function<Time(Time, std::shared_ptr<const void>&)>;
  using ConsumeFn = std::function<void(const Message&)>;
  struct Output {
    std::string flow;
    const Codec* codec;
    OutputOptions options;
    ProduceFn produce;
    int cls;  // 0 prediction, 2 observation: the key's second member
    Time next_t = 0;
    std::uint64_t seq = 0;
    std::size_t num_sinks = 0;
    bool pending = false;          // produced, not yet delivered to every sink (thesis' Em state)
    bool event = false;            // event flow: entries (messages and grants) wait in `entries`
    Time granted = 0;              // event flow: the last entry's t (no message before it)
    std::uint64_t seen_epoch = 0;  // event flow: request_epoch() when last served
    std::deque<Message> entries;
    Message msg;
    std::unique_ptr<OutputPort> port;
    std::vector<Tap*> taps;
  };
  struct Input {
    std::string flow;
    const Codec* codec;
    std::size_t queue;
    ConsumeFn consume;
    Time next_t = 0;
    std::uint64_t seq = 0;
    bool event = false;         // event flow: next_t is the front message's t or horizon
    Time horizon = 0;           // event flow: no message before it
    Time requested = kTimeMax;  // event flow: the last request made (kTimeMax: none)
    std::unique_ptr<InputPort> port;
    LatePolicy late = LatePolicy::kBlock;
    std::chrono::nanoseconds tolerance{0};
    bool missing = false;  // drop_late: message #seq skipped, not arrived; next_t unknown
  };
  enum class Kind { kNone, kOutput, kInput };
  struct Event {
    Kind kind = Kind::kNone;
    std::size_t index = 0;
    bool clock = false;  // blocked until wake_ (a deadline)
  };
  using Clock = Pacer::Clock;

  void add_output(const std::string& flow, const Codec& codec, OutputOptions options,
                  ProduceFn produce);
  void add_input(const std::string& flow, const Codec& codec, InputOptions options,
                 ConsumeFn consume);
  Event select() const;
  Event select(Time* best_t, int* best_cls) const;  // with the event's key
  void stage(std::size_t index, std::shared_ptr<const void> payload, Time next);
  bool emit(Output& out);   // false: blocked
  bool consume(Input& in);  // false: blocked
  RunStatus run_paced();
  Event select_paced(Clock::time_point now, Clock::time_point* wake) const;
  void check_message(const Input& in, const Message& m) const;
  bool passed(const Input& in) const;
  void skip(Input& in, std::size_t index, Clock::time_point now, Clock::time_point deadline,
            const char* how);
  void discard_arrivals(Clock::time_point now);
  void record(FlowTiming& flow, Time t, Clock::time_point deadline, Clock::time_point now);
  void summarise_drops();
  // Event flows (node_events.cpp).
  void stage_event(std::size_t index, std::shared_ptr<const void> payload);
  Time lower_bound() const;
  void refresh_event_inputs();
  bool serve_events(bool finishing);  // false: blocked on an event output (blocked_ set)
  void request_events();
  bool consume_event(Input& in);  // false: nothing buffered
  bool events_due();
  void start_event_output(Output& out);
  void start_event_input(Input& in);
  // Marks the callback running and its timestamp, for emit().
  struct CallbackScope {
    CallbackScope(Node& n, Time t) : node(n) {
      node.in_callback_ = true;
      node.callback_t_ = t;
    }
    ~CallbackScope() { node.in_callback_ = false; }
    CallbackScope(const CallbackScope&) = delete;
    CallbackScope& operator=(const CallbackScope&) = delete;
    Node& node;
  };

  std::string name_;
  std::size_t default_queue_;
  std::vector<Output> outputs_;
  std::vector<Input> inputs_;
  Time stop_ = kTimeMax;
  std::atomic<Time> stop_request_{kTimeMax};  // request_stop(); applied by the node's thread
  bool apply_stop_request();                  // true if it lowered stop_
  Time time_ = 0;
  std::atomic<Time> reached_{0};  // time_, for other threads (reached())
  void advance_to(Time t) {
    time_ = t;
    reached_.store(t, std::memory_order_release);
  }
  bool attached_ = false;
  bool finished_ = false;
  Event blocked_;
  std::size_t due_ = static_cast<std::size_t>(-1);  // manual output waiting for send()
  RunControl* control_ = nullptr;
  std::uint64_t consumed_ = 0;
  std::uint64_t emitted_ = 0;
  std::uint64_t queue_entries_ = 0;
  std::uint64_t dropped_ = 0;
  std::size_t missing_ = 0;  // drop_late inputs whose skipped message has not arrived
  int last_cls_ = -1;        // class of the last event performed (0, 1, 2; -1 before any)
  std::uint64_t grants_ = 0;
  std::uint64_t requests_ = 0;
  bool has_events_ = false;  // the node has event outputs or inputs
  bool in_callback_ = false;
  Time callback_t_ = 0;  // timestamp of the callback running (emit()'s timestamp)
  Signal signal_;
  // Pacing.
  const Pacer* pacer_ = nullptr;
  NodeTiming timing_;
  Clock::time_point wake_ = Clock::time_point::max();
  Clock::time_point next_warning_{};
  std::uint64_t behind_ = 0;  // events late beyond behind_threshold_s since the last warning
  std::int64_t late_ns_ = 0, behind_ns_ = 0;
  Clock::duration warn_period_{};
};

}  // namespace dsaam
