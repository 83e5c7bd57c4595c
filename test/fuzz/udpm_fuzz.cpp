// SPDX-License-Identifier: MIT
// libFuzzer target: any datagrams through the udpm receive path of the LCM transport
// (LCM's LC02/LC03 framing and fragment reassembly, before the flow decoder). The input
// is a sequence of datagrams, each [sender: 1 byte][length: 2 bytes, big-endian][bytes].
// The fuzz build (make fuzz) makes it a libFuzzer binary; the test suite replays its corpus.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dsaam/lcm/udpm_receiver.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static dsaam::lcm::UdpmReceiver receiver(dsaam::lcm::UdpmAddress{"239.255.76.67", 7698, 0},
                                           {"a/x", "DSAAM_HELLO"});
  const auto check = [](const std::string& channel, const std::uint8_t* d, std::size_t n) {
    if (channel != "a/x" && channel != "DSAAM_HELLO") __builtin_trap();
    volatile std::uint8_t sum = 0;  // touch every byte handed over (ASan checks the range)
    for (std::size_t i = 0; i < n; ++i) sum = static_cast<std::uint8_t>(sum + d[i]);
  };
  std::size_t at = 0;
  while (at + 3 <= size) {
    const std::uint64_t sender = data[at];
    const std::size_t len = std::size_t{data[at + 1]} << 8 | data[at + 2];
    at += 3;
    const std::size_t n = len < size - at ? len : size - at;
    receiver.feed(data + at, n, sender, check);
    at += n;
  }
  return 0;
}
