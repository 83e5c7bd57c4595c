// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

#include "dsaam/pacing.hpp"

namespace dsaam {

/// What a process of a run was started from, besides its topology (which its presence
/// carries anyway): the processes of one run must agree on both, or their results would
/// differ from the run in one process without any error. 0 means "not told": two processes
/// that were not told agree.
struct RunIdentity {
  /// The run's configuration (a mission file, a seed...): e.g. hash_name() of its canonical
  /// text. Two files that differ only in layout or comments should give the same value.
  std::uint64_t config = 0;
  /// The build of the process (its sources), e.g. hash_name() of version and commit.
  std::uint64_t build = 0;
  /// The build as a person reads it ("skyobs 0.1.0 1b95a49"), for this node's errors.
  std::string build_text;
};

/// Start, liveness, pacing and identity of a run of one node per process, whatever the
/// medium: every transport of one node per process takes these.
struct PeerOptions {
  double start_timeout_s = 10.0;  ///< [s] wait for every peer at start
  double peer_timeout_s = 5.0;    ///< [s] a running peer silent this long has died
  double hello_period_s = 0.05;   ///< [s] presence period, below peer_timeout_s
  /// Real-time mode (off by default). Every process of a run must pace alike: a peer with
  /// another factor is refused at the start barrier.
  PacingOptions pacing;
  /// A peer started from another configuration or build is refused at the start barrier,
  /// with what differs.
  RunIdentity identity;
};

}  // namespace dsaam
