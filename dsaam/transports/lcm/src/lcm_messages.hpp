// SPDX-License-Identifier: MIT
// The LCM transport's control messages (dsaam.ack_t, dsaam.hello_t): channels and codecs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <dsaam/ack_t.hpp>
#include <dsaam/hello_t.hpp>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "dsaam/peer_runtime.hpp"

namespace dsaam::lcm {

inline constexpr const char* kHelloChannel = "DSAAM_HELLO";
// The acknowledgements of `sink` to `source`: one channel per pair, so that each ack
// reaches the one process that needs it.
inline std::string ack_channel(const std::string& sink, const std::string& source) {
  return "DSAAM_ACK/" + sink + "/" + source;
}

template <class T>
bool decode_lcm(T& v, const std::uint8_t* data, std::size_t len) {
  try {
    return v.decode(data, 0, static_cast<int>(len)) == static_cast<int>(len);
  } catch (const std::exception&) {
    return false;  // e.g. a string length that makes std::string throw
  }
}

template <class T>
std::vector<std::uint8_t> encode_lcm(const T& v) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(v.getEncodedSize()));
  v.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

// LCM 1.3.1 sizes arrays before checking them against the buffer: check the count of an
// ack_t first (fingerprint, utime, sink string, topology_id, num_flows).
inline bool plausible_ack(const std::uint8_t* d, std::size_t len) {
  auto be32 = [&](std::size_t at) {
    return static_cast<std::int32_t>(std::uint32_t{d[at]} << 24 | std::uint32_t{d[at + 1]} << 16 |
                                     std::uint32_t{d[at + 2]} << 8 | std::uint32_t{d[at + 3]});
  };
  std::size_t at = 16;
  if (len < at + 4) return false;
  const std::int32_t sink_len = be32(at);
  if (sink_len < 1 || static_cast<std::size_t>(sink_len) > len) return false;
  at += 4 + static_cast<std::size_t>(sink_len) + 8;
  if (len < at + 4) return false;
  const std::int32_t n = be32(at);
  return n >= 0 && static_cast<std::size_t>(n) * 21 <= len;  // >= 21 bytes an entry
}

// hello_t has no "matched" phase: a node says hello once subscribed, i.e. matched.
inline std::int8_t to_wire(PeerPhase p) {
  static const std::int8_t kWire[] = {hello_t::PHASE_WAITING, hello_t::PHASE_WAITING,
                                      hello_t::PHASE_RUNNING, hello_t::PHASE_DONE,
                                      hello_t::PHASE_ABORTED};
  return kWire[static_cast<int>(p)];
}

/// The phase a hello says, or nothing if it is no phase of ours.
inline std::optional<PeerPhase> from_wire(std::int8_t phase) {
  static const PeerPhase kPhases[] = {PeerPhase::kMatched, PeerPhase::kRunning, PeerPhase::kDone,
                                      PeerPhase::kAborted};
  if (phase < hello_t::PHASE_WAITING || phase > hello_t::PHASE_ABORTED) return std::nullopt;
  return kPhases[phase];
}

}  // namespace dsaam::lcm
