// SPDX-License-Identifier: MIT
// Writes valid flow datagrams into DIR: the seed corpus of dsaam_wire_fuzz, so the fuzzer
// starts past the header checks.   dsaam_wire_seed DIR
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/envelope.hpp"

namespace {
struct Payload {
  double x, y;
  std::int32_t k;
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dsaam_wire_seed DIR\n");
    return 2;
  }
  for (int i = 0; i < 4; ++i) {
    dsaam::Message m;
    m.t = i * 10;
    m.next = i * 10 + 1 + i;
    m.seq = static_cast<std::uint64_t>(i);
    m.payload = std::make_shared<Payload>(Payload{1.0 * i, -2.0, i});
    std::vector<std::uint8_t> d;
    dsaam::encode_data(dsaam::codec_for<Payload>(), m, 11, 22, d);
    const std::string path = std::string(argv[1]) + "/seed" + std::to_string(i);
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 1;
    std::fwrite(d.data(), 1, d.size(), f);
    std::fclose(f);
  }
  return 0;
}
