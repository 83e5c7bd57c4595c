// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

#include "dsaam/topology.hpp"

namespace dsaam {

/// 64-bit FNV-1a of a name: the id of a node on every transport's wire.
std::uint64_t hash_name(const std::string& name);

/// Digest of everything two processes of one system must agree on: nodes, flows, sources,
/// sinks, queues, start times, types and payload fingerprints. Every transport carries it
/// in each message and presence, so a process started from another topology is refused.
std::uint64_t topology_id(const Topology& topology);

}  // namespace dsaam
