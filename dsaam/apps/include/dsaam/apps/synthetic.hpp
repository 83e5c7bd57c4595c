// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/node.hpp"

namespace dsaam::apps {

/// The state of one synthetic node: a 64-bit digest of everything it consumed.
struct SyntheticState {
  std::string name;
  std::uint64_t work = 0;
  std::uint64_t digest = 0;
  std::uint64_t consumed = 0;
};

/// Declares node `name` of `spec` on `node`: one output per flow it sources, one input per
/// flow it sinks (file order). Each consumed message (flow, timestamp, payload) is folded
/// into state.digest, after `work` iterations of synthetic compute; each emitted payload is
/// derived from the node's digest at emission. @pre state outlives the run.
void declare_synthetic_node(Node& node, const TopologySpec& spec, SyntheticState& state);

/// The mixing function of the digest (splitmix64 finaliser).
std::uint64_t mix64(std::uint64_t x);

/// `node <name> t=<final time> consumed=<count> digest=<16 hex>`
std::string node_line(const Node& node, const SyntheticState& state);

}  // namespace dsaam::apps
