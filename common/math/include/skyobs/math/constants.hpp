// SPDX-License-Identifier: MIT
// The mathematical constants every part uses, defined once (C++17 has no std::numbers).
#pragma once

namespace skyobs::math {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;  // exact: a power-of-two multiple
inline constexpr double kDeg = kPi / 180.0;  ///< [rad/deg] degrees to radians

}  // namespace skyobs::math
