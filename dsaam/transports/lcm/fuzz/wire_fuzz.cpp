// SPDX-License-Identifier: MIT
// libFuzzer target: any bytes through the flow-datagram decoder of the LCM transport
// (the path every received datagram takes). Build with -DDSAAM_FUZZ=ON and clang.
#include <cstddef>
#include <cstdint>

#include "dsaam/lcm/wire.hpp"

namespace {
struct Payload {
  double x, y;
  std::int32_t k;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto r = dsaam::lcm::decode_data(dsaam::codec_for<Payload>(), data, size);
  if (r.ok && (r.message.next <= r.message.t || !r.message.payload)) __builtin_trap();
  return 0;
}
