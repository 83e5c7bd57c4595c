// SPDX-License-Identifier: MIT
#include "dsaam/envelope.hpp"

#include <array>
#include <dsaam/header_t.hpp>
#include <exception>
#include <string>

namespace dsaam {

namespace {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32()): `crc` is the CRC of what came before,
// 0 to start. Computed here so that the DSAAM library needs no compression library.
std::uint32_t crc32(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// CRC-32 of the payload and every header field but the CRC itself: any flipped bit of the
// envelope is caught (the LCM fingerprint covers the header's type).
std::int32_t envelope_crc(const std::uint8_t* payload, std::size_t n, const header_t& h) {
  std::uint32_t crc = crc32(0, payload, n);
  const std::int64_t fields[] = {h.utime,     h.next_utime,  h.seq,
                                 h.source_id, h.topology_id, h.payload_size};
  crc = crc32(crc, reinterpret_cast<const std::uint8_t*>(fields), sizeof fields);
  return static_cast<std::int32_t>(crc);
}

bool decode_header(const std::uint8_t* data, std::size_t len, header_t& h) {
  const std::size_t hs = header_size();
  return len >= hs && h.decode(data + (len - hs), 0, static_cast<int>(hs)) == static_cast<int>(hs);
}

}  // namespace

std::size_t header_size() {
  static const std::size_t n = static_cast<std::size_t>(header_t{}.getEncodedSize());
  return n;
}

void encode_data(const Codec& codec, const Message& m, std::uint64_t source_id,
                 std::uint64_t topology, std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  codec.encode(m.payload.get(), out);
  const std::size_t payload_size = out.size() - start;
  header_t h;
  h.utime = m.t;
  h.next_utime = m.next;
  h.seq = static_cast<std::int64_t>(m.seq);
  h.source_id = static_cast<std::int64_t>(source_id);
  h.topology_id = static_cast<std::int64_t>(topology);
  h.payload_size = static_cast<std::int32_t>(payload_size);
  h.payload_crc = envelope_crc(out.data() + start, payload_size, h);
  const std::size_t hs = header_size();
  out.resize(out.size() + hs);
  h.encode(out.data() + start + payload_size, 0, static_cast<int>(hs));
}

namespace {

DecodedData decode(const Codec& codec, const std::uint8_t* data, std::size_t len, bool event) {
  DecodedData d;
  const std::size_t hs = header_size();
  if (len < hs) {
    d.error = "datagram of " + std::to_string(len) + " bytes is shorter than the DSAAM header (" +
              std::to_string(hs) + ")";
    return d;
  }
  header_t h;
  if (!decode_header(data, len, h)) {
    d.error = "no valid DSAAM header at the end of the datagram (fingerprint mismatch)";
    return d;
  }
  const std::size_t payload_size = len - hs;
  if (h.payload_size < 0 || static_cast<std::size_t>(h.payload_size) != payload_size) {
    d.error = "header says " + std::to_string(h.payload_size) + " payload bytes, datagram has " +
              std::to_string(payload_size);
    return d;
  }
  if (envelope_crc(data, payload_size, h) != h.payload_crc) {
    d.error = "CRC mismatch (corrupted datagram)";
    return d;
  }
  if (event ? h.next_utime < h.utime : h.next_utime <= h.utime) {
    d.error = "next timestamp " + std::to_string(h.next_utime) +
              " is not after t=" + std::to_string(h.utime);
    return d;
  }
  if (h.seq < 0) {
    d.error = "negative sequence number " + std::to_string(h.seq);
    return d;
  }
  std::shared_ptr<const void> payload;
  if (event && payload_size == 0) {  // a grant
    d.ok = true;
    d.message.t = h.utime;
    d.message.next = h.next_utime;
    d.message.seq = static_cast<std::uint64_t>(h.seq);
    d.source_id = static_cast<std::uint64_t>(h.source_id);
    d.topology = static_cast<std::uint64_t>(h.topology_id);
    return d;
  }
  std::string why;
  try {
    payload = codec.decode(data, payload_size, &why);
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (!payload) {
    d.error = std::string("payload does not decode as ") + codec.type_name +
              (why.empty() ? "" : ": " + why);
    return d;
  }
  d.ok = true;
  d.message.t = h.utime;
  d.message.next = h.next_utime;
  d.message.seq = static_cast<std::uint64_t>(h.seq);
  d.message.payload = std::move(payload);
  d.source_id = static_cast<std::uint64_t>(h.source_id);
  d.topology = static_cast<std::uint64_t>(h.topology_id);
  return d;
}

}  // namespace

DecodedData decode_data(const Codec& codec, const std::uint8_t* data, std::size_t len) {
  return decode(codec, data, len, false);
}

DecodedData decode_event_data(const Codec& codec, const std::uint8_t* data, std::size_t len) {
  return decode(codec, data, len, true);
}

std::optional<EnvelopeHeader> read_header(const std::uint8_t* data, std::size_t len) {
  header_t h;
  if (!decode_header(data, len, h)) return std::nullopt;
  EnvelopeHeader e;
  e.t = h.utime;
  e.next = h.next_utime;
  e.seq = h.seq;
  e.source_id = static_cast<std::uint64_t>(h.source_id);
  e.topology = static_cast<std::uint64_t>(h.topology_id);
  e.payload_size = h.payload_size;
  return e;
}

}  // namespace dsaam
