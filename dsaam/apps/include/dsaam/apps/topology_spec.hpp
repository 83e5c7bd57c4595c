// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dsaam/time.hpp"
#include "dsaam/topology.hpp"

namespace dsaam::apps {

/// A synthetic DSAAM system as written in a topology YAML file:
/// @code{.yaml}
/// stop: 100000            # [us] every node stops here
/// nodes:
///   - name: a
///     work: 0             # [iterations] synthetic compute per message (optional)
/// flows:
///   - name: a/pos
///     from: a
///     to: [b, c]
///     start: 0            # [us] first timestamp
///     period: [4, 6]      # [us] cycled per message (or one number)
///     type: pred          # pred | obs
///     queue: 3            # sink buffer size (optional, default 3)
/// @endcode
struct TopologySpec {
  struct NodeSpec {
    std::string name;
    std::uint64_t work = 0;
  };
  struct FlowSpec {
    std::string name;
    std::string from;
    std::vector<std::string> to;
    Time start = 0;
    std::vector<Time> periods;
    FlowType type = FlowType::kPrediction;
    std::size_t queue = 3;
  };
  Time stop = 0;
  std::vector<NodeSpec> nodes;
  std::vector<FlowSpec> flows;
};

/// Parses a topology file. @throws std::runtime_error naming the file, the key and what was
/// expected (e.g. "topo.yaml: flows[2] (a/pos): 'period' must be > 0, got -1").
TopologySpec load_topology(const std::string& path);
/// Parses topology YAML text; `origin` names it in errors.
TopologySpec parse_topology(const std::string& yaml, const std::string& origin = "<yaml>");
/// Writes a spec back as YAML that parse_topology() reads to the same spec.
std::string to_yaml(const TopologySpec& spec);

/// Options of generate_topology().
struct GenerateOptions {
  int min_nodes = 2;
  int max_nodes = 6;
  double obs_fraction = 0.3;  ///< chance that a flow is an observation flow (if acyclic)
  Time stop = 200;            ///< [us]
};

/// A random well-formed topology from `seed`: cycles, fan-out, variable periods, mixed flow
/// types (never a directed observation cycle), queue sizes 1-4, several flows per node.
TopologySpec generate_topology(std::uint64_t seed, const GenerateOptions& options = {});

/// The number of messages each flow emits before `spec.stop`, from the periods alone.
std::vector<std::uint64_t> expected_messages(const TopologySpec& spec);

}  // namespace dsaam::apps
