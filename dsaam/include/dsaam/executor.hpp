// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/node.hpp"

namespace dsaam {

/// How the nodes of one process are run. Results are bit-identical either way.
enum class Executor {
  kThreads,  ///< one thread per node; a blocked node spins briefly, then sleeps
  kSingle,   ///< all nodes cooperatively on the calling thread, in a fixed order
};

/// "threads" or "single". @throws std::invalid_argument otherwise.
Executor parse_executor(const std::string& name);
const char* to_string(Executor executor);

/// How a blocked node's thread waits.
struct WaitPolicy {
  int spin = 0;  ///< [iterations] pause-spins before yielding
  /// [iterations] sched_yield() calls before sleeping on the node's signal. Yielding
  /// beats both spinning and sleeping when nodes outnumber cores (planets: several times
  /// the message rate of sleeping at once; docs/results/slam_tuning.md).
  int yield = 100;
};

/// What the nodes of one run share: how they wait, and the stop flag that the first error
/// raises (every node's signal is then notified, so no one sleeps through it).
struct RunControl {
  WaitPolicy wait;
  std::atomic<bool> abort{false};
  std::vector<Node*> nodes;
  /// Records `error` if it is the first, stops every node.
  void fail(std::exception_ptr error);
  std::exception_ptr error() const;

 private:
  mutable std::mutex mu_;
  std::exception_ptr error_;
};

/// Blocks until the event `node` is blocked on can progress or `abort` is set: pause-spins,
/// then sched_yield()s, then sleeps on the node's signal (WaitPolicy).
void wait_until_ready(Node& node, const WaitPolicy& wait, const std::atomic<bool>& abort);

/// Nodes on threads of their own (one each), from construction to join().
class ThreadGroup {
 public:
  ThreadGroup(const std::vector<Node*>& nodes, RunControl& control, const std::vector<int>& cpus);
  ~ThreadGroup();
  /// Waits for every thread; rethrows the run's first error.
  void join();

 private:
  RunControl& control_;
  std::vector<std::thread> threads_;
};

/// Runs one node on the calling thread until it finishes or `abort` becomes true (set by
/// another thread, which then notifies the node's signal). Exceptions from the node
/// propagate.
void run_node(Node& node, const WaitPolicy& wait, const std::atomic<bool>& abort);

/// Runs `nodes` (already attached) with `executor`. `cpus`, if not empty, pins node i's
/// thread to cpus[i % cpus.size()] (threads executor). The first error stops every node
/// and is rethrown; a stall of the single-threaded executor (impossible for a validated
/// topology with a correct transport) throws std::logic_error describing each node's wait.
void execute(const std::vector<Node*>& nodes, Executor executor, const WaitPolicy& wait = {},
             const std::vector<int>& cpus = {});

}  // namespace dsaam
