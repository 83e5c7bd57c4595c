// SPDX-License-Identifier: MIT
#pragma once
// What a test that plays a DSAAM node over LCM by publishing datagrams itself needs: its
// presence on DSAAM_HELLO.
#include <lcm/lcm.h>

#include <cstdint>
#include <dsaam/hello_t.hpp>
#include <string>
#include <vector>

namespace dsaam::test {

/// Says hello as node 'a' of the topology `topo_id`.
inline void publish_hello(lcm_t* l, std::uint64_t topo_id, std::int8_t phase,
                          const std::string& reason = {}) {
  dsaam::hello_t h;
  h.utime = 0;
  h.node = "a";
  h.topology_id = static_cast<std::int64_t>(topo_id);
  h.phase = phase;
  h.reason = reason;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(h.getEncodedSize()));
  h.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm_publish(l, "DSAAM_HELLO", buf.data(), static_cast<unsigned>(buf.size()));
}

}  // namespace dsaam::test
