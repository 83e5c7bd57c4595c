// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dsaam/codec.hpp"
#include "dsaam/message.hpp"
#include "dsaam/time.hpp"

namespace dsaam {

/// The envelope of one flow message as bytes (an LCM datagram, an LCM log event): the
/// codec's encoding of the payload, then DSAAM's header (dsaam.header_t, LCM-encoded, fixed
/// size) carrying t, next, seq, source, topology and a CRC-32 of the rest. The payload comes
/// first so that lcm-spy and lcm-logger decode it as its own type (LCM decoders ignore
/// trailing bytes). Appends to `out`.
void encode_data(const Codec& codec, const Message& m, std::uint64_t source_id,
                 std::uint64_t topology, std::vector<std::uint8_t>& out);

/// The outcome of decoding an envelope. On failure `error` says what was wrong and
/// `message` is empty; nothing of a rejected envelope is ever consumed.
struct DecodedData {
  bool ok = false;
  std::string error;
  Message message;
  std::uint64_t source_id = 0;
  std::uint64_t topology = 0;
};

/// Decodes an envelope of `len` bytes (any bytes: malformed input is an error, never a
/// crash). Checks the header's fingerprint and sizes, the CRC, that next > t and that the
/// payload decodes with `codec` to exactly its size.
DecodedData decode_data(const Codec& codec, const std::uint8_t* data, std::size_t len);

/// As decode_data, for an event flow (FlowType::kEvent): next >= t (delta = 0), and an
/// empty payload is a grant ("no message before t"; `message.payload` null).
DecodedData decode_event_data(const Codec& codec, const std::uint8_t* data, std::size_t len);

/// DSAAM's metadata of an envelope, as its header says.
struct EnvelopeHeader {
  Time t = 0;
  Time next = 0;
  std::int64_t seq = 0;
  std::uint64_t source_id = 0;
  std::uint64_t topology = 0;
  std::int32_t payload_size = 0;
};

/// The header at the end of an envelope, without checking the payload or the CRC (for
/// readers that only index envelopes, e.g. by seq); nullopt if the last header_size() bytes
/// are not a DSAAM header.
std::optional<EnvelopeHeader> read_header(const std::uint8_t* data, std::size_t len);

/// Size of the header after the payload.
std::size_t header_size();

}  // namespace dsaam
