// SPDX-License-Identifier: MIT
// Fuzz target: any bytes through msgs::decode<T> of every catalog type (the first byte
// picks T). An accepted buffer re-encodes to exactly the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "skyobs/msgs/decode.hpp"

namespace {

template <class T>
void one(const std::uint8_t* data, std::size_t size) {
  const skyobs::msgs::Decoded<T> d = skyobs::msgs::decode<T>(data, size);
  if (!d) return;
  const std::vector<std::uint8_t> again = skyobs::msgs::encode(d.value());
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace skyobs;  // NOLINT(google-build-using-namespace): the catalog's types
  void (*const decoders[])(const std::uint8_t*, std::size_t) = {
      one<actuator_command_t>,   one<aircraft_sensors_t>,
      one<aircraft_state_t>,     one<camera_image_t>,
      one<control_plan_t>,       one<coverage_plan_t>,
      one<covisibility_edge_t>,  one<covisibility_graph_t>,
      one<dubins_segment_t>,     one<error_model_prediction_t>,
      one<gp_hyperparameters_t>, one<gp_model_t>,
      one<gp_sample_t>,          one<keyframe_pose_t>,
      one<keyframe_t>,           one<mission_status_t>,
      one<wind_sample_t>};
  constexpr std::size_t n = sizeof decoders / sizeof decoders[0];
  decoders[data[0] % n](data + 1, size - 1);
  return 0;
}
