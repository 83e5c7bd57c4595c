// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dsaam/codec.hpp"
#include "dsaam/message.hpp"
#include "dsaam/topology.hpp"

namespace dsaam::lcm {

/// 64-bit FNV-1a of a name (node ids on the wire).
std::uint64_t hash_name(const std::string& name);

/// Digest of everything two processes must agree on: nodes, flows, sources, sinks,
/// queues, start times, types and payload fingerprints. Exchanged in every datagram.
std::uint64_t topology_id(const Topology& topology);

/// One flow datagram: the LCM encoding of the payload, then DSAAM's header
/// (dsaam.header_t, fixed size) carrying t, next, seq, source, topology and a CRC-32 of
/// the payload. Appends to `out`.
void encode_data(const Codec& codec, const Message& m, std::uint64_t source_id,
                 std::uint64_t topology, std::vector<std::uint8_t>& out);

/// The outcome of decoding a flow datagram. On failure `error` says what was wrong and
/// `message` is empty; nothing of a rejected datagram is ever consumed.
struct DecodedData {
  bool ok = false;
  std::string error;
  Message message;
  std::uint64_t source_id = 0;
  std::uint64_t topology = 0;
};

/// Decodes a flow datagram of `len` bytes (any bytes: malformed input is an error, never
/// a crash). Checks the header's fingerprint and sizes, the CRC, that next > t and that
/// the payload decodes with `codec` to exactly its size.
DecodedData decode_data(const Codec& codec, const std::uint8_t* data, std::size_t len);

/// Size of the header after the payload.
std::size_t header_size();

}  // namespace dsaam::lcm
