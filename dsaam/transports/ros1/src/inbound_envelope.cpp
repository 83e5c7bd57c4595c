// SPDX-License-Identifier: MIT
#include "dsaam/ros1/inbound_envelope.hpp"

#include <string>

namespace dsaam::ros1 {

namespace {

// roscpp copies integers in host order (it assumes a little-endian host), so do we.
template <class T>
bool take(const std::uint8_t*& p, const std::uint8_t* end, T& value) {
  if (static_cast<std::size_t>(end - p) < sizeof(T)) return false;
  std::memcpy(&value, p, sizeof(T));
  p += sizeof(T);
  return true;
}

}  // namespace

bool decode_envelope(const std::uint8_t* data, std::size_t size, dsaam_ros1::Envelope& out,
                     std::string* error) {
  const std::uint8_t* p = data;
  const std::uint8_t* const end = data + size;
  auto fail = [&](const std::string& why) {
    // The reason first: the reject log tells reasons apart by their text before any digit.
    if (error) *error = why + " (a dsaam_ros1/Envelope of " + std::to_string(size) + " bytes)";
    return false;
  };
  if (!take(p, end, out.t) || !take(p, end, out.next) || !take(p, end, out.seq) ||
      !take(p, end, out.source_id) || !take(p, end, out.topology_id)) {
    return fail("the message ends inside its header");
  }
  std::uint32_t count = 0;
  if (!take(p, end, count)) return fail("the message ends before the payload's count");
  const auto left = static_cast<std::size_t>(end - p);
  if (count > left) {
    return fail("payload count " + std::to_string(count) + " exceeds the " + std::to_string(left) +
                " bytes left");
  }
  if (count < left) {
    return fail(std::to_string(left - count) + " bytes after the payload's " +
                std::to_string(count));
  }
  out.payload.assign(p, p + count);
  return true;
}

}  // namespace dsaam::ros1
