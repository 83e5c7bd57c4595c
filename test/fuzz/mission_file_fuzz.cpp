// SPDX-License-Identifier: MIT
// Fuzz target: any text as a cloud mission file (YAML): it is read or refused with an
// error naming the file, never a crash or another exception; what is read writes back
// (to_yaml) to a file that reads again, and from there to_yaml is a fixed point. (Not from
// the first write: the wind_field section goes through as the YAML it was, which the
// emitter may normalise once; the world's reader checks its keys when the mission is built.)
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "skyobs/mission/cloud_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string again;
  try {
    again = skyobs::mission::to_yaml(
        skyobs::mission::cloud_mission_config_from_yaml(text, "fuzz.yaml", "/nonexistent"));
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find("fuzz.yaml") == std::string::npos) __builtin_trap();
    return 0;
  }
  const std::string second = skyobs::mission::to_yaml(
      skyobs::mission::cloud_mission_config_from_yaml(again, "again.yaml", "/nonexistent"));
  const std::string third = skyobs::mission::to_yaml(
      skyobs::mission::cloud_mission_config_from_yaml(second, "second.yaml", "/nonexistent"));
  if (third != second) __builtin_trap();
  return 0;
}
