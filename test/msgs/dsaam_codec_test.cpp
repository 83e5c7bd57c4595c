// SPDX-License-Identifier: MIT
// DSAAM's codec of the catalog types decodes through msgs::decode: a forged count that the
// bytes cannot hold is refused before anything is allocated, by the codec, by the envelope
// decoder, and by a node over LCM, which names it, counts it and goes on.
#include <gtest/gtest.h>
#include <lcm/lcm.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <dsaam/hello_t.hpp>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/envelope.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/node.hpp"
#include "scripted_peer.hpp"
#include "skyobs/msgs/decode.hpp"
#include "test_ports.hpp"

// Bytes allocated while `g_counting` is set: the decoders' allocations, measured.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_allocated{0};
}  // namespace

// Every form of the global new and delete is replaced, so that all pair with malloc/free
// (AddressSanitizer checks the pairs).
void* operator new(std::size_t size, const std::nothrow_t& /*tag*/) noexcept {
  if (g_counting) g_allocated += size;
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size) {
  if (void* p = operator new(size, std::nothrow)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t /*size*/) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t& /*tag*/) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t /*size*/) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t& /*tag*/) noexcept {
  std::free(p);
}

namespace {

using skyobs::control_plan_t;

// A control_plan_t of two slices, encoded, and the offset of its num_slices field (after
// the fingerprint and the six fields before it).
std::vector<std::uint8_t> plan_bytes() {
  control_plan_t p{};
  p.utime = 5;
  p.slice_duration_us = 1000000;
  p.airspeed = 15;
  p.num_slices = 2;
  p.turn_radius = {100, -100};
  p.p_in = {20, 30};
  return skyobs::msgs::encode(p);
}
constexpr std::size_t kNumSlicesAt = 8 + 8 + 4 + 8 + 8 + 8 + 8;

// The plan with num_slices forged to 2^31 - 1: valid fingerprint, absurd count.
std::vector<std::uint8_t> forged_plan_bytes() {
  std::vector<std::uint8_t> b = plan_bytes();
  b[kNumSlicesAt] = 0x7f;
  b[kNumSlicesAt + 1] = b[kNumSlicesAt + 2] = b[kNumSlicesAt + 3] = 0xff;
  return b;
}

// A codec that encodes whatever bytes it is given as the payload: forged envelopes with
// a valid header and CRC.
const dsaam::Codec& raw_codec() {
  static const dsaam::Codec c = [] {
    dsaam::Codec r = dsaam::codec_for<control_plan_t>();
    r.encode = [](const void* p, std::vector<std::uint8_t>& out) {
      const auto& b = *static_cast<const std::vector<std::uint8_t>*>(p);
      out.insert(out.end(), b.begin(), b.end());
    };
    return r;
  }();
  return c;
}

std::vector<std::uint8_t> envelope(const std::vector<std::uint8_t>& payload, dsaam::Time t,
                                   std::uint64_t seq, std::uint64_t topology) {
  dsaam::Message m;
  m.t = t;
  m.next = t + 1;
  m.seq = seq;
  m.payload = std::make_shared<std::vector<std::uint8_t>>(payload);
  std::vector<std::uint8_t> d;
  dsaam::encode_data(raw_codec(), m, dsaam::hash_name("a"), topology, d);
  return d;
}

TEST(DsaamCodecTest, CatalogTypesDecodeThroughTheBoundedDecoder) {
  const dsaam::Codec& codec = dsaam::codec_for<control_plan_t>();
  const std::vector<std::uint8_t> good = plan_bytes();
  std::string error;
  const auto p = codec.decode(good.data(), good.size(), &error);
  ASSERT_NE(p, nullptr) << error;
  EXPECT_EQ(static_cast<const control_plan_t*>(p.get())->p_in[1], 30);

  const std::vector<std::uint8_t> forged = forged_plan_bytes();
  g_allocated = 0;
  g_counting = true;
  const auto f = codec.decode(forged.data(), forged.size(), &error);
  g_counting = false;
  EXPECT_EQ(f, nullptr);
  EXPECT_NE(error.find("num_slices = 2147483647"), std::string::npos) << error;
  // The error text is all a refusal allocates: far below one slice array of the count.
  EXPECT_LT(g_allocated.load(), 64 * forged.size() + 4096) << g_allocated.load();

  // A trailing byte is refused too (the raw LCM decoder would accept it).
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  EXPECT_EQ(codec.decode(longer.data(), longer.size(), &error), nullptr);
  EXPECT_NE(error.find("trailing"), std::string::npos) << error;
}

TEST(DsaamCodecTest, TheEnvelopeDecoderNamesTheForgedField) {
  const auto d = envelope(forged_plan_bytes(), 0, 0, 42);
  g_allocated = 0;
  g_counting = true;
  const dsaam::DecodedData r =
      dsaam::decode_data(dsaam::codec_for<control_plan_t>(), d.data(), d.size());
  g_counting = false;
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("payload does not decode as control_plan_t"), std::string::npos)
      << r.error;
  EXPECT_NE(r.error.find("num_slices"), std::string::npos) << r.error;
  EXPECT_LT(g_allocated.load(), 64 * d.size() + 4096) << g_allocated.load();
}

// Sink 'b' over LCM, the test playing source 'a': the forged datagram (valid CRC, header
// and fingerprint) comes first; b counts and names it and consumes the real messages.
TEST(DsaamCodecTest, ANodeOverLcmRefusesAForgedCountAndGoesOn) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(20000 + (dsaam::test::hashed_pid() + 911) % 30000) +
      "?ttl=0";
  using dsaam::Time;
  dsaam::Node a("a"), b("b");
  dsaam::OutputOptions oo;
  oo.start = 0;
  a.publish<control_plan_t>(
      "a/plan", [](Time t, control_plan_t&) { return t + 1; }, oo);
  std::vector<std::int64_t> consumed;
  b.subscribe<control_plan_t>(
      "a/plan", [&](const control_plan_t& m, Time, Time) { consumed.push_back(m.num_slices); });
  dsaam::TopologyBuilder tb;
  a.declare(tb);
  b.declare(tb);
  const dsaam::Topology topo = tb.build();
  const std::uint64_t topo_id = dsaam::topology_id(topo);
  dsaam::lcm::LcmOptions lo;
  lo.url = url;
  lo.peer.start_timeout_s = 5;
  dsaam::lcm::LcmTransport tr("b", lo);
  tr.connect(topo);
  b.attach(topo, tr, /*stop=*/2);
  std::string error;
  ::testing::internal::CaptureStderr();
  std::thread runner([&] {
    try {
      tr.run(b);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  lcm_t* l = lcm_create(url.c_str());
  ASSERT_NE(l, nullptr);
  std::atomic<std::int8_t> phase{dsaam::hello_t::PHASE_RUNNING};
  std::atomic<bool> stop{false};
  std::thread hello([&] {
    while (!stop) {
      dsaam::test::publish_hello(l, topo_id, phase);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  auto send = [&](const std::vector<std::uint8_t>& payload, Time t) {
    const auto d = envelope(payload, t, static_cast<std::uint64_t>(t), topo_id);
    lcm_publish(l, "a/plan", d.data(), static_cast<unsigned>(d.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  };
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // barrier
  send(forged_plan_bytes(), 0);
  send(plan_bytes(), 0);
  send(plan_bytes(), 1);
  phase = dsaam::hello_t::PHASE_DONE;
  runner.join();
  stop = true;
  hello.join();
  lcm_destroy(l);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(error, "");
  EXPECT_EQ(consumed, (std::vector<std::int64_t>{2, 2}));
  EXPECT_EQ(tr.stats().rejected, 1u);
  EXPECT_NE(log.find("rejected datagram on 'a/plan': payload does not decode as "
                     "control_plan_t: skyobs::msgs::decode<control_plan_t>: field "
                     "turn_radius"),
            std::string::npos)
      << log;
}

}  // namespace
