// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include "coverage_checks.hpp"
#include "skyobs/math/constants.hpp"

namespace {

using skyobs::coverage::CoverageConfig;
using skyobs::coverage::CoveragePlan;
using skyobs::coverage::DubinsSegment;
using skyobs::coverage::plan_coverage;
using skyobs::coverage::wrap_angle;
using Polygon = std::vector<Eigen::Vector2d>;
using skyobs::coverage::testing::expect_valid_coverage;

using skyobs::math::kPi;

Polygon rectangle() {
  return {{0, 0}, {1200, 0}, {1200, 700}, {0, 700}};
}
Polygon l_shape() {
  return {{0, 0}, {1500, 0}, {1500, 400}, {400, 400}, {400, 1300}, {0, 1300}};
}
// Two prongs: the sweep splits into separate cells above the base.
Polygon u_shape() {
  return {{0, 0},      {1400, 0},  {1400, 1000}, {1000, 1000},
          {1000, 350}, {400, 350}, {400, 1000},  {0, 1000}};
}
Polygon irregular() {
  return {{0, 0}, {900, -150}, {1300, 300}, {1000, 800}, {600, 500}, {200, 900}, {-250, 400}};
}

TEST(CoverageConfigTest, FootprintOfTheThesisCamera) {
  CoverageConfig cfg;  // 150 m, HFOV 61 deg, 800x600
  EXPECT_NEAR(cfg.footprint_width(), 2.0 * 150.0 * std::tan(30.5 * kPi / 180.0), 1e-9);
  EXPECT_NEAR(cfg.footprint_width(), 176.714, 0.001);
  EXPECT_NEAR(cfg.footprint_length(), 132.535, 0.001);
  cfg.overlap = 0.3;
  EXPECT_NEAR(cfg.leg_spacing(), 0.7 * 176.714, 0.001);
}

TEST(CoverageConfigTest, RejectsOutOfRangeValuesNamingThem) {
  CoverageConfig cfg;
  cfg.overlap = 1.0;
  try {
    cfg.validate();
    FAIL() << "overlap 1.0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos);
  }
  cfg = CoverageConfig{};
  cfg.turn_radius = 0.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
  cfg = CoverageConfig{};
  EXPECT_THROW(plan_coverage({{0, 0}, {1, 1}}, cfg), std::invalid_argument);
  EXPECT_THROW(plan_coverage({{0, 0}, {1, 1}, {2, 2}}, cfg), std::invalid_argument);  // zero area
}

class CoverageSweep : public ::testing::TestWithParam<std::tuple<int, double, double>> {};

Polygon shape(int i) {
  switch (i) {
    case 0:
      return rectangle();
    case 1:
      return l_shape();
    case 2:
      return u_shape();
    default:
      return irregular();
  }
}

TEST_P(CoverageSweep, PathIsContinuousTurnsNoTighterThanRadiusAndCoversAtOverlap) {
  const auto [shape_id, overlap, radius] = GetParam();
  const Polygon poly = shape(shape_id);
  CoverageConfig cfg;
  cfg.overlap = overlap;
  cfg.turn_radius = radius;
  const CoveragePlan plan = plan_coverage(poly, cfg);
  expect_valid_coverage(poly, cfg, plan, 13.0);
}

INSTANTIATE_TEST_SUITE_P(ShapesOverlapsRadii, CoverageSweep,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3),
                                            ::testing::Values(0.3, 0.6, 0.9),
                                            ::testing::Values(35.0, 50.0)));

TEST(CoveragePlannerTest, SkipsLegsAndFliesThemOnTheWayBack) {
  CoverageConfig cfg;
  cfg.overlap = 0.8;  // spacing 35.3 m < 2 R = 80 m: every third line in a pass
  cfg.turn_radius = 40.0;
  const CoveragePlan plan = plan_coverage(rectangle(), cfg);
  EXPECT_EQ(plan.skip, 3);
  EXPECT_EQ(plan.num_cells, 1);
  ASSERT_GE(plan.legs.size(), 9u);
  // First pass goes up by three lines, the second comes back down.
  EXPECT_EQ(plan.legs[1].row - plan.legs[0].row, 3);
  int down = 0;
  for (std::size_t i = 0; i + 1 < plan.legs.size(); ++i)
    down += plan.legs[i + 1].row < plan.legs[i].row;
  EXPECT_GT(down, 2);
}

TEST(CoveragePlannerTest, NonConvexAreaSplitsIntoCells) {
  CoverageConfig cfg;
  cfg.sweep_angle = 0.0;  // legs along x: the two prongs of the U are separate cells
  const CoveragePlan plan = plan_coverage(u_shape(), cfg);
  EXPECT_GE(plan.num_cells, 3);
}

TEST(CoveragePlannerTest, AutomaticSweepFollowsTheNarrowDirection) {
  CoverageConfig cfg;
  const Polygon tall = {{0, 0}, {300, 0}, {300, 2000}, {0, 2000}};
  const CoveragePlan plan = plan_coverage(tall, cfg);
  EXPECT_NEAR(std::abs(std::sin(plan.sweep_angle)), 1.0, 1e-9);  // legs along y
}

TEST(CoveragePlannerTest, SameInputSamePlan) {
  CoverageConfig cfg;
  cfg.overlap = 0.7;
  const CoveragePlan a = plan_coverage(irregular(), cfg);
  const CoveragePlan b = plan_coverage(irregular(), cfg);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].start.p_W, b.segments[i].start.p_W);
    EXPECT_EQ(a.segments[i].length, b.segments[i].length);
  }
}

}  // namespace
