// SPDX-License-Identifier: MIT
// The LCM datagram codec and the fault injector: malformed input is an error, never a crash.
#include "dsaam/lcm/wire.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/lcm/fault_injector.hpp"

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
  dsaam::lcm::encode_data(dsaam::codec_for<Pose>(), m, 42, 7, out);
  return out;
}

TEST(LcmWireTest, RoundTripsMetadataAndPayload) {
  const auto d = datagram(msg(10, 14, 3, {1.5, -2, 3e9}));
  EXPECT_EQ(d.size(), sizeof(Pose) + dsaam::lcm::header_size());
  const auto r = dsaam::lcm::decode_data(dsaam::codec_for<Pose>(), d.data(), d.size());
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

TEST(LcmWireTest, RejectsTruncatedCorruptedAndInconsistentDatagrams) {
  const auto& codec = dsaam::codec_for<Pose>();
  const auto good = datagram(msg(10, 14, 3, {1, 2, 3}));
  for (std::size_t n = 0; n < good.size(); ++n) {
    const auto r = dsaam::lcm::decode_data(codec, good.data(), n);
    EXPECT_FALSE(r.ok) << "prefix of " << n << " bytes accepted";
    EXPECT_FALSE(r.error.empty());
    EXPECT_EQ(r.message.payload, nullptr);
  }
  auto flipped = good;
  flipped[2] ^= 0x10;  // payload byte
  EXPECT_THAT(dsaam::lcm::decode_data(codec, flipped.data(), flipped.size()).error,
              HasSubstr("CRC mismatch"));
  auto fingerprint = good;
  fingerprint[sizeof(Pose)] ^= 1;  // first byte of the header's LCM fingerprint
  EXPECT_THAT(dsaam::lcm::decode_data(codec, fingerprint.data(), fingerprint.size()).error,
              HasSubstr("no valid DSAAM header"));
  auto longer = good;
  longer.insert(longer.begin(), 0);  // one byte more before the header
  EXPECT_THAT(dsaam::lcm::decode_data(codec, longer.data(), longer.size()).error,
              HasSubstr("header says 24 payload bytes, datagram has 25"));
  const auto backwards = datagram(msg(14, 14, 3, {1, 2, 3}));
  EXPECT_THAT(dsaam::lcm::decode_data(codec, backwards.data(), backwards.size()).error,
              HasSubstr("next timestamp 14 is not after t=14"));
  // A payload of another size decodes as nothing (the codec checks the length).
  std::vector<std::uint8_t> other;
  dsaam::lcm::encode_data(
      dsaam::codec_for<double>(),
      [] {
        dsaam::Message m;
        m.t = 0;
        m.next = 1;
        m.payload = std::make_shared<double>(1.0);
        return m;
      }(),
      1, 1, other);
  EXPECT_THAT(dsaam::lcm::decode_data(codec, other.data(), other.size()).error,
              HasSubstr("payload does not decode"));
}

TEST(LcmWireTest, RandomBytesNeverCrashAndAreRejected) {
  const auto& codec = dsaam::codec_for<Pose>();
  std::mt19937_64 rng(2024);
  const auto good = datagram(msg(0, 1, 0, {1, 2, 3}));
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> d = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f)
      d[rng() % d.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    if (rng() % 3 == 0) d.resize(rng() % (d.size() + 8));
    const auto r = dsaam::lcm::decode_data(codec, d.data(), d.size());
    if (d == good) continue;
    EXPECT_FALSE(r.ok) << "corruption " << i << " accepted";
  }
}

TEST(LcmWireTest, TopologyIdChangesWithTheTopology) {
  dsaam::TopologyBuilder a, b;
  for (auto* bl : {&a, &b}) {
    bl->add_node("x");
    bl->add_node("y");
    bl->add_output("x", "f", 0, dsaam::FlowType::kPrediction, &dsaam::codec_for<Pose>(), {});
  }
  a.add_input("y", "f", 3, &dsaam::codec_for<Pose>());
  b.add_input("y", "f", 2, &dsaam::codec_for<Pose>());
  EXPECT_NE(dsaam::lcm::topology_id(a.build()), dsaam::lcm::topology_id(b.build()));
  EXPECT_EQ(dsaam::lcm::topology_id(a.build()), dsaam::lcm::topology_id(a.build()));
}

TEST(FaultInjectorTest, InjectsTheRequestedFractionsAndLosesOnlyDrops) {
  dsaam::lcm::FaultOptions o;
  o.drop = 0.1;
  o.duplicate = 0.1;
  o.reorder = 0.1;
  o.seed = 3;
  std::vector<int> seen;
  dsaam::lcm::FaultInjector fi(o, [&](const std::string&, const std::vector<std::uint8_t>& d) {
    seen.push_back(d[0] | d[1] << 8);
  });
  const int n = 20000;
  for (int i = 0; i < n; ++i)
    fi.send("c", {static_cast<std::uint8_t>(i & 0xff), static_cast<std::uint8_t>(i >> 8)});
  fi.flush_due();
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  fi.flush_due();
  EXPECT_NEAR(static_cast<double>(fi.dropped()) / n, 0.1, 0.01);
  EXPECT_NEAR(static_cast<double>(fi.reordered()) / n, 0.09, 0.01);
  EXPECT_NEAR(static_cast<double>(fi.duplicated()) / n, 0.081, 0.01);
  EXPECT_EQ(seen.size(), n - fi.dropped() + fi.duplicated());
  int out_of_order = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) out_of_order += seen[i] < seen[i - 1];
  EXPECT_GT(out_of_order, 1000);
  o.drop = 1.5;
  EXPECT_THROW(
      dsaam::lcm::FaultInjector(o, [](const std::string&, const std::vector<std::uint8_t>&) {}),
      std::invalid_argument);
}

}  // namespace
