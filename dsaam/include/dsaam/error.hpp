// SPDX-License-Identifier: MIT
#pragma once

#include <stdexcept>
#include <string>

namespace dsaam {

/// A breach of the DSAAM time contract at run time (thesis 2.3 rules 1-4): a message with
/// the wrong timestamp, a next timestamp that does not move forward, a message that would
/// step back in time. The message names the node, the flow and the times.
class ContractError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A malformed system (thesis 2.4.2.1 well-formedness, plus the observation-flow rule of
/// 2.6.2): an input without a source, two sources for one flow, a self loop, a directed
/// cycle of observation flows, mismatched payload types. Raised before anything runs.
class TopologyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A node's callback threw: the simulation stopped. what() names the node and the event.
class NodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dsaam
