// SPDX-License-Identifier: MIT
// Fuzz target: any bytes through DSAAM's envelope decoder (the path every datagram a node
// receives over LCM takes, and every event of a flow log), with three payload codecs: a
// trivially copyable struct, a fixed-size LCM type and a catalog type of variable length.
// The first byte picks the codec. An accepted envelope has next >= t and a payload.
#include <cstddef>
#include <cstdint>

#include "dsaam/apps/wire_types.hpp"
#include "dsaam/envelope.hpp"
#include "skyobs/msgs/decode.hpp"

namespace {
struct Payload {
  double x, y;
  std::int32_t k;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const dsaam::Codec* codecs[] = {
      &dsaam::codec_for<Payload>(), &dsaam::codec_for<dsaam::planet_vec2_t>(),
      &dsaam::codec_for<skyobs::control_plan_t>(), &dsaam::codec_for<skyobs::gp_model_t>()};
  const dsaam::Codec& codec = *codecs[data[0] % 4];
  const bool event = (data[0] & 0x80) != 0;
  const auto r = event ? dsaam::decode_event_data(codec, data + 1, size - 1)
                       : dsaam::decode_data(codec, data + 1, size - 1);
  if (r.ok && (r.message.next < r.message.t || (!event && !r.message.payload))) __builtin_trap();
  return 0;
}
