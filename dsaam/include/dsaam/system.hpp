// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/executor.hpp"
#include "dsaam/node.hpp"
#include "dsaam/topology.hpp"
#include "dsaam/transport.hpp"

namespace dsaam {

/// Options of System::run().
struct RunOptions {
  Time stop = kTimeMax;                 ///< every node stops before this timestamp
  Executor executor = Executor::kThreads;
  WaitPolicy wait;
  std::vector<int> cpus;                ///< optional pinning, see execute()
};

/// Figures of a run. Wall time is for reports only; no result depends on it.
struct RunStats {
  double wall_s = 0;
  std::uint64_t messages = 0;       ///< messages emitted (unique)
  std::uint64_t queue_entries = 0;  ///< messages times sinks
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

  /// The validated topology of the declared nodes. @throws TopologyError.
  Topology topology() const;

  /// Validates, attaches every node to `transport` (in-process when null) and runs to
  /// `options.stop`. A system runs once. @throws TopologyError, ContractError, NodeError.
  RunStats run(const RunOptions& options, Transport* transport = nullptr);

 private:
  std::vector<std::unique_ptr<Node>> nodes_;
  bool ran_ = false;
};

}  // namespace dsaam
