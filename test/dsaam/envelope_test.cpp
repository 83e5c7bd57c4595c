// SPDX-License-Identifier: MIT
// The envelope of a flow message (payload, then dsaam.header_t) and the identities it
// carries: malformed input is an error, never a crash, and the bytes never change.
#include "dsaam/envelope.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dsaam/identity.hpp"

namespace {

using ::testing::HasSubstr;

struct Pose {
  double x, y, z;
};

dsaam::Message msg(dsaam::Time t, dsaam::Time next, std::uint64_t seq, Pose p) {
  dsaam::Message m;
  m.t = t;
  m.next = next;
  m.seq = seq;
  m.payload = std::make_shared<Pose>(p);
  return m;
}

std::vector<std::uint8_t> datagram(const dsaam::Message& m) {
  std::vector<std::uint8_t> out;
  dsaam::encode_data(dsaam::codec_for<Pose>(), m, 42, 7, out);
  return out;
}

TEST(EnvelopeTest, RoundTripsMetadataAndPayload) {
  const auto d = datagram(msg(10, 14, 3, {1.5, -2, 3e9}));
  EXPECT_EQ(d.size(), sizeof(Pose) + dsaam::header_size());
  const auto r = dsaam::decode_data(dsaam::codec_for<Pose>(), d.data(), d.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.message.t, 10);
  EXPECT_EQ(r.message.next, 14);
  EXPECT_EQ(r.message.seq, 3u);
  EXPECT_EQ(r.source_id, 42u);
  EXPECT_EQ(r.topology, 7u);
  const auto& p = *static_cast<const Pose*>(r.message.payload.get());
  EXPECT_EQ(p.x, 1.5);
  EXPECT_EQ(p.z, 3e9);
}

// The envelope is what LCM logs and other processes hold: its bytes, the CRC included, are
// fixed (this is the envelope of the message above, as every release has written it).
TEST(EnvelopeTest, BytesAreTheWireFormat) {
  const auto d = datagram(msg(10, 14, 3, {1.5, -2, 3e9}));
  std::string hex;
  for (const std::uint8_t b : d) {
    char x[3];
    std::snprintf(x, sizeof x, "%02x", b);
    hex += x;
  }
  EXPECT_EQ(hex,
            "000000000000f83f00000000000000c0000000c00b5ae641"  // the payload (24 bytes)
            "0a6489b191f75173"                                  // header_t's fingerprint
            "000000000000000a000000000000000e0000000000000003"  // t, next, seq
            "000000000000002a0000000000000007"                  // source, topology
            "00000018"                                          // payload size
            "2cffa70d");                                        // CRC-32
}

TEST(EnvelopeTest, ReadsTheHeaderWithoutThePayload) {
  const auto d = datagram(msg(10, 14, 3, {1, 2, 3}));
  const auto h = dsaam::read_header(d.data(), d.size());
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->t, 10);
  EXPECT_EQ(h->next, 14);
  EXPECT_EQ(h->seq, 3);
  EXPECT_EQ(h->source_id, 42u);
  EXPECT_EQ(h->topology, 7u);
  EXPECT_EQ(h->payload_size, 24);
  EXPECT_FALSE(dsaam::read_header(d.data(), dsaam::header_size() - 1).has_value());
  auto other = d;
  other[sizeof(Pose)] ^= 1;  // the header's fingerprint
  EXPECT_FALSE(dsaam::read_header(other.data(), other.size()).has_value());
}

TEST(EnvelopeTest, RejectsTruncatedCorruptedAndInconsistentDatagrams) {
  const auto& codec = dsaam::codec_for<Pose>();
  const auto good = datagram(msg(10, 14, 3, {1, 2, 3}));
  for (std::size_t n = 0; n < good.size(); ++n) {
    const auto r = dsaam::decode_data(codec, good.data(), n);
    EXPECT_FALSE(r.ok) << "prefix of " << n << " bytes accepted";
    EXPECT_FALSE(r.error.empty());
    EXPECT_EQ(r.message.payload, nullptr);
  }
  auto flipped = good;
  flipped[2] ^= 0x10;  // payload byte
  EXPECT_THAT(dsaam::decode_data(codec, flipped.data(), flipped.size()).error,
              HasSubstr("CRC mismatch"));
  auto fingerprint = good;
  fingerprint[sizeof(Pose)] ^= 1;  // first byte of the header's LCM fingerprint
  EXPECT_THAT(dsaam::decode_data(codec, fingerprint.data(), fingerprint.size()).error,
              HasSubstr("no valid DSAAM header"));
  auto longer = good;
  longer.insert(longer.begin(), 0);  // one byte more before the header
  EXPECT_THAT(dsaam::decode_data(codec, longer.data(), longer.size()).error,
              HasSubstr("header says 24 payload bytes, datagram has 25"));
  const auto backwards = datagram(msg(14, 14, 3, {1, 2, 3}));
  EXPECT_THAT(dsaam::decode_data(codec, backwards.data(), backwards.size()).error,
              HasSubstr("next timestamp 14 is not after t=14"));
  // A payload of another size decodes as nothing (the codec checks the length).
  std::vector<std::uint8_t> other;
  dsaam::encode_data(
      dsaam::codec_for<double>(),
      [] {
        dsaam::Message m;
        m.t = 0;
        m.next = 1;
        m.payload = std::make_shared<double>(1.0);
        return m;
      }(),
      1, 1, other);
  EXPECT_THAT(dsaam::decode_data(codec, other.data(), other.size()).error,
              HasSubstr("payload does not decode"));
}

TEST(EnvelopeTest, RandomBytesNeverCrashAndAreRejected) {
  const auto& codec = dsaam::codec_for<Pose>();
  std::mt19937_64 rng(2024);
  const auto good = datagram(msg(0, 1, 0, {1, 2, 3}));
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> d = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f)
      d[rng() % d.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    if (rng() % 3 == 0) d.resize(rng() % (d.size() + 8));
    const auto r = dsaam::decode_data(codec, d.data(), d.size());
    if (d == good) continue;
    EXPECT_FALSE(r.ok) << "corruption " << i << " accepted";
  }
}

TEST(IdentityTest, TopologyIdChangesWithTheTopology) {
  dsaam::TopologyBuilder a, b;
  for (auto* bl : {&a, &b}) {
    bl->add_node("x");
    bl->add_node("y");
    bl->add_output("x", "f", 0, dsaam::FlowType::kPrediction, &dsaam::codec_for<Pose>(), {});
  }
  a.add_input("y", "f", 3, &dsaam::codec_for<Pose>());
  b.add_input("y", "f", 2, &dsaam::codec_for<Pose>());
  EXPECT_NE(dsaam::topology_id(a.build()), dsaam::topology_id(b.build()));
  EXPECT_EQ(dsaam::topology_id(a.build()), dsaam::topology_id(a.build()));
}

}  // namespace
