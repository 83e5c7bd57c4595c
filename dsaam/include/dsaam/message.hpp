// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>

#include "dsaam/time.hpp"

namespace dsaam {

/// What travels on a flow: the payload plus DSAAM's metadata. `next` is the flow's next
/// timestamp (thesis 2.3: the period may change per message, so each message says it).
/// The payload is immutable and shared between sinks (no copy on fan-out in process);
/// transports that cross a process boundary encode it with the flow's codec.
struct Message {
  Time t = 0;             ///< timestamp of this message
  Time next = 0;          ///< timestamp of the next message on the flow (> t)
  std::uint64_t seq = 0;  ///< 0-based index of the message on its flow
  std::shared_ptr<const void> payload;
};

}  // namespace dsaam
