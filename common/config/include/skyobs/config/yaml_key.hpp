// SPDX-License-Identifier: MIT
#pragma once

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace skyobs::config {

/// [rad/deg] degrees to radians, for keys written in degrees.
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Reads `node[key]` into `value` when the key is present (else leaves the default).
/// @throws std::runtime_error "<where>: key '<key>': <yaml-cpp's reason>" on a malformed value.
template <typename T>
void read_key(const YAML::Node& node, const char* key, T& value, const std::string& where) {
  if (!node[key]) return;
  try {
    value = node[key].as<T>();
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": key '" + key + "': " + e.what());
  }
}

}  // namespace skyobs::config
