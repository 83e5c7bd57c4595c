// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/executor.hpp"
#include "dsaam/node.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/tap.hpp"
#include "dsaam/timing.hpp"
#include "dsaam/topology.hpp"
#include "dsaam/transport.hpp"

namespace dsaam {

/// Options of System::run().
struct RunOptions {
  Time stop = kTimeMax;  ///< every node stops before this timestamp
  Executor executor = Executor::kThreads;
  WaitPolicy wait;
  std::vector<int> cpus;  ///< optional pinning, see execute()
  /// Real-time mode: off by default (as fast as possible). When on, the epoch (simulation
  /// time 0) is 1 ms after start().
  PacingOptions pacing;
  /// Paced: the wall time of simulation time 0 [ns since the Unix epoch, system_clock], e.g.
  /// agreed with the outside world beforehand; 0: 1 ms after start().
  std::int64_t epoch_realtime_ns = 0;
  /// When not null, the run ends early once it becomes non-zero (e.g. util's SIGINT flag):
  /// System::request_stop(stop_align, stop_margin, stop_phase) is called for it, from a thread of
  /// the run that looks at the flag every 10 ms.
  const std::atomic<int>* stop_flag = nullptr;
  Time stop_align = 1;
  Time stop_margin = 100000;
  Time stop_phase = 0;
};

/// Figures of a run. Wall time is for reports only; no result depends on it.
struct RunStats {
  double wall_s = 0;
  std::uint64_t messages = 0;       ///< messages emitted (unique)
  std::uint64_t queue_entries = 0;  ///< messages times sinks
  std::uint64_t dropped = 0;        ///< messages skipped by drop_late inputs
  TimingStats timing;               ///< a paced run's timing (factor 0 when not paced)
  /// The stop time request_stop() set (kTimeMax: the run went to RunOptions::stop); and
  /// whether the run is exactly the run with that stop time (see request_stop()).
  Time stopped_at = kTimeMax;
  bool stop_exact = true;
};

/// A whole DSAAM system in one process: declare nodes and their flows, then run it over
/// the in-process transport (or another one given to run()).
///
/// @code
///   dsaam::System sys;
///   auto& a = sys.add_node("a");   // declare flows with a.publish / a.subscribe
///   auto& b = sys.add_node("b");
///   sys.run({/*stop=*/100});
/// @endcode
class System {
 public:
  /// @throws TopologyError on a duplicate name.
  Node& add_node(const std::string& name, std::size_t default_queue = 3);
  /// @throws std::out_of_range if there is no such node.
  Node& node(const std::string& name);
  const std::vector<std::unique_ptr<Node>>& nodes() const { return nodes_; }

  /// Observes `flows` passively (every flow when empty) during run(): `callback` gets each
  /// emitted message on a thread of its own (see Tap); run() returns once it has seen them
  /// all. A callback's exception is rethrown by run() after the simulation.
  void tap(std::vector<std::string> flows, TapCallback callback);

  /// Typed form: `fn(msg, t, next)` for every message of `flow`. The payload type must be
  /// the flow's (checked by run(), TopologyError otherwise).
  template <class T>
  void tap(const std::string& flow, std::function<void(const T& msg, Time t, Time next)> fn) {
    typed_taps_.push_back({flow, &codec_for<T>()});
    tap({flow}, [fn = std::move(fn)](const std::string&, const Message& m) {
      fn(*static_cast<const T*>(m.payload.get()), m.t, m.next);
    });
  }

  /// The validated topology of the declared nodes. @throws TopologyError.
  Topology topology() const;

  /// Validates, attaches every node to `transport` (in-process when null) and runs to
  /// `options.stop`. A system runs once. @throws TopologyError, ContractError, NodeError.
  RunStats run(const RunOptions& options, Transport* transport = nullptr);

  /// As run(), in two halves, for systems with manual nodes (Node::publish_manual): start()
  /// launches every other node on a thread of its own and returns; your threads then drive
  /// the manual nodes with Node::next() / Node::send(); join() waits for the end and
  /// rethrows the first error of any node. Threads executor only.
  void start(const RunOptions& options, Transport* transport = nullptr);
  RunStats join();

  /// Ends a started run early, cleanly, from any thread (a signal handler's flag, an
  /// operator): every node stops before the returned time t, and join() returns once every
  /// node finished.
  ///  - Paced: t is the first multiple of `align` [us] at least `margin` [us] of simulation
  ///    time after the wall clock now. No node can have performed an event that late (none
  ///    runs before its deadline), so the run is the same as one started with stop time t.
  ///  - As fast as possible: t is the first multiple of `align` at least `margin` after the
  ///    furthest time a node has reached, so that no node waits for a message that will not
  ///    come. A node that went past t before it read the request (it reads it before every
  ///    event) keeps what it did: the run is then not exactly the run with stop time t, and
  ///    RunStats::stop_exact says so.
  /// With a `phase`, t is the first such time plus phase (a mission of D seconds stops at
  /// D s + 1 us: align 1 s, phase 1 us). The first request counts; a later one returns its
  /// t. @throws std::logic_error if the run is not started.
  Time request_stop(Time align = 1, Time margin = 100000, Time phase = 0);

 private:
  std::vector<std::unique_ptr<Node>> nodes_;
  struct TapSpec {
    std::vector<std::string> flows;
    TapCallback callback;
  };
  std::vector<TapSpec> taps_;
  struct TypedTap {
    std::string flow;
    const Codec* codec;
  };
  std::vector<TypedTap> typed_taps_;
  bool ran_ = false;
  // State of a started run.
  struct Running;
  std::shared_ptr<Running> running_;
};

}  // namespace dsaam
