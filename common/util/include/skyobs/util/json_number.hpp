// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

namespace skyobs::util {

/// `v` as a JSON number, or null when it is NaN or infinite: JSON has neither, and a report
/// must stay readable by every JSON parser.
inline nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace skyobs::util
