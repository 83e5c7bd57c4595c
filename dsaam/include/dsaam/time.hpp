// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <string>

namespace dsaam {

/// Simulation time in microseconds (`int64` us of sim time, docs/architecture.md). DSAAM only
/// needs a totally ordered set with addition (thesis 2.3), so the unit is the user's
/// convention: the planets benchmark counts "ticks" in the same type.
using Time = std::int64_t;

/// A time later than any message: the timestamp of an ended flow.
inline constexpr Time kTimeMax = std::numeric_limits<Time>::max();

/// "t=123" or "t=end", for error messages.
std::string to_string_time(Time t);

}  // namespace dsaam
