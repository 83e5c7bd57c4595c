// SPDX-License-Identifier: MIT
#include "dsaam/lcm/wire.hpp"

#include <zlib.h>

#include <dsaam/header_t.hpp>
#include <exception>
#include <string>

namespace dsaam::lcm {

std::uint64_t hash_name(const std::string& name) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::uint64_t topology_id(const Topology& topology) {
  std::string s;
  for (const auto& n : topology.nodes()) s += "node " + n + "\n";
  for (const auto& f : topology.flows()) {
    s += "flow " + f.name + " from " + f.source + " start " + std::to_string(f.start) + " " +
         to_string(f.type) + " type " + (f.codec ? f.codec->type_name : "?") + " " +
         std::to_string(f.codec ? f.codec->fingerprint : 0) + " to";
    for (const auto& k : f.sinks) s += " " + k.node + ":" + std::to_string(k.queue);
    s += "\n";
  }
  return hash_name(s);
}

namespace {
// CRC-32 of the payload and every header field but the CRC itself: any flipped bit of the
// datagram is caught (the LCM fingerprint covers the header's type).
std::int32_t datagram_crc(const std::uint8_t* payload, std::size_t n, const header_t& h) {
  uLong crc = crc32(0L, payload, static_cast<uInt>(n));
  const std::int64_t fields[] = {h.utime,     h.next_utime,  h.seq,
                                 h.source_id, h.topology_id, h.payload_size};
  crc = crc32(crc, reinterpret_cast<const Bytef*>(fields), sizeof fields);
  return static_cast<std::int32_t>(crc);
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
  h.payload_crc = datagram_crc(out.data() + start, payload_size, h);
  const std::size_t hs = header_size();
  out.resize(out.size() + hs);
  h.encode(out.data() + start + payload_size, 0, static_cast<int>(hs));
}

DecodedData decode_data(const Codec& codec, const std::uint8_t* data, std::size_t len) {
  DecodedData d;
  const std::size_t hs = header_size();
  if (len < hs) {
    d.error = "datagram of " + std::to_string(len) + " bytes is shorter than the DSAAM header (" +
              std::to_string(hs) + ")";
    return d;
  }
  header_t h;
  if (h.decode(data + (len - hs), 0, static_cast<int>(hs)) != static_cast<int>(hs)) {
    d.error = "no valid DSAAM header at the end of the datagram (fingerprint mismatch)";
    return d;
  }
  const std::size_t payload_size = len - hs;
  if (h.payload_size < 0 || static_cast<std::size_t>(h.payload_size) != payload_size) {
    d.error = "header says " + std::to_string(h.payload_size) + " payload bytes, datagram has " +
              std::to_string(payload_size);
    return d;
  }
  if (datagram_crc(data, payload_size, h) != h.payload_crc) {
    d.error = "CRC mismatch (corrupted datagram)";
    return d;
  }
  if (h.next_utime <= h.utime) {
    d.error = "next timestamp " + std::to_string(h.next_utime) +
              " is not after t=" + std::to_string(h.utime);
    return d;
  }
  if (h.seq < 0) {
    d.error = "negative sequence number " + std::to_string(h.seq);
    return d;
  }
  std::shared_ptr<const void> payload;
  try {
    payload = codec.decode(data, payload_size);
  } catch (const std::exception& e) {
    d.error = std::string("payload does not decode as ") + codec.type_name + ": " + e.what();
    return d;
  }
  if (!payload) {
    d.error = "payload does not decode as " + codec.type_name;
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

}  // namespace dsaam::lcm
