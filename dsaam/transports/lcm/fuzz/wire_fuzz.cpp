// SPDX-License-Identifier: MIT
// libFuzzer target: any bytes through the envelope decoder of DSAAM's core (the
// path every LCM datagram a node receives takes). Build with -DDSAAM_FUZZ=ON and clang.
#include <cstddef>
#include <cstdint>

#include "dsaam/envelope.hpp"

namespace {
struct Payload {
  double x, y;
  std::int32_t k;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto r = dsaam::decode_data(dsaam::codec_for<Payload>(), data, size);
  if (r.ok && (r.message.next <= r.message.t || !r.message.payload)) __builtin_trap();
  return 0;
}
