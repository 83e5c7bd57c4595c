// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_plan_message.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace {

using namespace skyobs::coverage;

TEST(CoveragePlanMessageTest, RoundTripsThroughLcmEncoding) {
  CoverageConfig cfg;
  cfg.overlap = 0.5;
  const CoveragePlan plan = plan_coverage({{0, 0}, {800, 0}, {800, 600}, {0, 600}}, cfg);
  const skyobs::coverage_plan_t msg = to_message(plan, 1000000, 0, 3, 150.0, 15.0);
  EXPECT_EQ(msg.num_segments, static_cast<int>(plan.segments.size()));
  std::vector<std::uint8_t> buf(msg.getEncodedSize());
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  skyobs::coverage_plan_t decoded;
  ASSERT_EQ(decoded.decode(buf.data(), 0, static_cast<int>(buf.size())),
            static_cast<int>(buf.size()));
  EXPECT_DOUBLE_EQ(decoded.segments[0].p_W[2], 150.0);
  const std::vector<DubinsSegment> back = segments_from_message(decoded);
  ASSERT_EQ(back.size(), plan.segments.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].start.p_W, plan.segments[i].start.p_W);
    EXPECT_EQ(back[i].turn_radius, plan.segments[i].turn_radius);
    EXPECT_EQ(back[i].length, plan.segments[i].length);
  }
}

TEST(CoveragePlanMessageTest, RejectsInconsistentMessages) {
  skyobs::coverage_plan_t msg;
  msg.num_segments = 2;
  EXPECT_THROW(segments_from_message(msg), std::invalid_argument);
  msg.num_segments = 1;
  msg.segments.resize(1);
  msg.segments[0].length = 0.0;
  msg.segments[0].turn_radius = 40.0;
  EXPECT_THROW(segments_from_message(msg), std::invalid_argument);
}

}  // namespace
