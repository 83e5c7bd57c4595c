// SPDX-License-Identifier: MIT
// What a DSAAM sink subscribes to over ROS 1: the bytes of a dsaam_ros1/Envelope, taken as
// roscpp received them and decoded by decode_envelope() within those bytes.
//
// Why not subscribe to dsaam_ros1/Envelope itself: roscpp's generated deserializer reads the
// payload's uint32 count and resizes the vector to it before it checks that the bytes are
// there, so one forged message (a valid header, count 2^31) allocates and zero-fills 2 GiB;
// and a message that fails to deserialize is dropped inside roscpp with a console line, where
// the transport can neither count nor name it. InboundEnvelope has the Envelope's MD5 sum,
// type and definition, so publishers of dsaam_ros1/Envelope connect to it unchanged.
// Requires roscpp and the generated dsaam_ros1 headers (the ROS 1 transport and its tests).
#pragma once

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dsaam_ros1/Envelope.h"

namespace dsaam::ros1 {

/// The serialised bytes of one dsaam_ros1/Envelope. Publishing one sends the bytes as they
/// are (how a test forges a message).
struct InboundEnvelope {
  std::vector<std::uint8_t> bytes;
};

/// Decodes ROS 1's serialisation of dsaam_ros1/Envelope (five little-endian 64-bit integers,
/// then the payload as a uint32 count and its bytes) into `out`. False, with the reason in
/// *error, if the bytes end early, the count exceeds the bytes left (checked before the
/// payload is allocated) or bytes are left over; `out` is then unspecified.
bool decode_envelope(const std::uint8_t* data, std::size_t size, dsaam_ros1::Envelope& out,
                     std::string* error);

}  // namespace dsaam::ros1

namespace ros::message_traits {

template <>
struct IsMessage<dsaam::ros1::InboundEnvelope> : TrueType {};
template <>
struct IsMessage<const dsaam::ros1::InboundEnvelope> : TrueType {};

template <>
struct MD5Sum<dsaam::ros1::InboundEnvelope> {
  static const char* value() { return MD5Sum<dsaam_ros1::Envelope>::value(); }
  static const char* value(const dsaam::ros1::InboundEnvelope&) { return value(); }
};

template <>
struct DataType<dsaam::ros1::InboundEnvelope> {
  static const char* value() { return DataType<dsaam_ros1::Envelope>::value(); }
  static const char* value(const dsaam::ros1::InboundEnvelope&) { return value(); }
};

template <>
struct Definition<dsaam::ros1::InboundEnvelope> {
  static const char* value() { return Definition<dsaam_ros1::Envelope>::value(); }
  static const char* value(const dsaam::ros1::InboundEnvelope&) { return value(); }
};

}  // namespace ros::message_traits

namespace ros::serialization {

// The whole message, as bytes: roscpp has already read exactly the message's length off the
// connection, so this copy is bounded by what arrived.
template <>
struct Serializer<dsaam::ros1::InboundEnvelope> {
  template <typename Stream>
  static void read(Stream& stream, dsaam::ros1::InboundEnvelope& m) {
    const std::uint32_t n = stream.getLength();
    const std::uint8_t* p = stream.advance(n);
    m.bytes.assign(p, p + n);
  }
  template <typename Stream>
  static void write(Stream& stream, const dsaam::ros1::InboundEnvelope& m) {
    const auto n = static_cast<std::uint32_t>(m.bytes.size());
    if (n > 0) std::memcpy(stream.advance(n), m.bytes.data(), n);
  }
  static std::uint32_t serializedLength(const dsaam::ros1::InboundEnvelope& m) {
    return static_cast<std::uint32_t>(m.bytes.size());
  }
};

}  // namespace ros::serialization
