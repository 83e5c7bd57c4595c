// SPDX-License-Identifier: MIT
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/msgs/decode.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>

#include <skyobs/wind_sample_t.hpp>

#include "dsaam/codec.hpp"
#include "dsaam/node.hpp"

namespace skyobs::mission {
namespace {

// Two sources of two flows, declared in the order b/x, a/y.
dsaam::Topology two_flows() {
  dsaam::Node a("a"), b("b"), sink("sink");
  auto producer = [](dsaam::Time t, wind_sample_t&) { return t + 10; };
  b.publish<wind_sample_t>("b/x", producer);
  a.publish<wind_sample_t>("a/y", producer);
  sink.subscribe<wind_sample_t>("b/x", [](const wind_sample_t&, dsaam::Time, dsaam::Time) {});
  sink.subscribe<wind_sample_t>("a/y", [](const wind_sample_t&, dsaam::Time, dsaam::Time) {});
  dsaam::TopologyBuilder builder;
  b.declare(builder);
  a.declare(builder);
  sink.declare(builder);
  return builder.build();
}

dsaam::Message sample(dsaam::Time t, std::uint64_t seq, double w) {
  auto s = std::make_shared<wind_sample_t>();
  s->utime = t;
  s->wind_W[2] = w;
  dsaam::Message m;
  m.t = t;
  m.next = t + 10;
  m.seq = seq;
  m.payload = s;
  return m;
}

TEST(FlowLogTest, CanonicalOrderWhateverTheRecordingOrder) {
  const dsaam::Topology topo = two_flows();
  FlowRecorder r1(topo), r2(topo);
  r1.record("a/y", sample(0, 0, 1));
  r1.record("b/x", sample(0, 0, 2));
  r1.record("b/x", sample(10, 1, 3));
  r1.record("a/y", sample(10, 1, 4));
  r2.record("b/x", sample(10, 1, 3));
  r2.record("b/x", sample(0, 0, 2));
  r2.record("a/y", sample(10, 1, 4));
  r2.record("a/y", sample(0, 0, 1));
  const auto e1 = r1.take_sorted();
  const auto e2 = r2.take_sorted();
  ASSERT_EQ(e1.size(), 4u);
  ASSERT_EQ(e2.size(), 4u);
  // Time first, then the flow's declaration order (b/x before a/y), then seq.
  EXPECT_EQ(e1[0].channel, "b/x");
  EXPECT_EQ(e1[1].channel, "a/y");
  EXPECT_EQ(e1[2].utime, 10);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(e1[i].channel, e2[i].channel);
    EXPECT_EQ(e1[i].data, e2[i].data);
  }
  EXPECT_THROW(r1.record("c/z", sample(0, 0, 1)), std::out_of_range);
}

TEST(FlowLogTest, LcmLogRoundTripAndPayloadDecodesAsItsOwnType) {
  const dsaam::Topology topo = two_flows();
  FlowRecorder r(topo);
  for (int k = 0; k < 5; ++k) r.record("a/y", sample(10 * k, k, 0.5 * k));
  const auto events = r.take_sorted();
  const std::string path = "/tmp/skyobs_flow_log_test_" + std::to_string(getpid()) + ".lcm";
  write_lcm_log(path, events);
  const auto back = read_lcm_log(path);
  ASSERT_EQ(back.size(), events.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].utime, events[i].utime);
    EXPECT_EQ(back[i].channel, events[i].channel);
    EXPECT_EQ(back[i].seq, events[i].seq);
    EXPECT_EQ(back[i].data, events[i].data);
    // An LCM subscriber (lcm-spy) decodes the payload at the front of the datagram.
    wind_sample_t s{};
    ASSERT_GT(s.decode(back[i].data.data(), 0, static_cast<int>(back[i].data.size())), 0);
    EXPECT_EQ(s.wind_W[2], 0.5 * i);
  }
  std::remove(path.c_str());
}

TEST(FlowLogTest, ForeignOrMissingLogsAreClearErrors) {
  EXPECT_THROW(read_lcm_log("/nonexistent/log.lcm"), std::runtime_error);
  // An LCM log whose event has no DSAAM header.
  const std::string path = "/tmp/skyobs_flow_log_bad_" + std::to_string(getpid()) + ".lcm";
  write_lcm_log(path, {LogEvent{5, "x", 0, {1, 2, 3}}});
  try {
    read_lcm_log(path);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no DSAAM header"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace skyobs::mission
