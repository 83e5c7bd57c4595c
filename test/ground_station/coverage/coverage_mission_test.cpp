// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_mission.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "coverage_checks.hpp"

namespace {

namespace fs = std::filesystem;
using skyobs::coverage::CoverageMission;
using skyobs::coverage::CoveragePlan;
using skyobs::coverage::load_coverage_mission;
using skyobs::coverage::plan_coverage;

constexpr double kPi = 3.14159265358979323846;

class CropMission : public ::testing::TestWithParam<const char*> {};

// The five crop mission areas (launch/missions/crop_*.yaml; thesis 3.5.3 examples): half to
// a few km across, each one planned and checked like the unit shapes.
TEST_P(CropMission, LoadsAndPlansAValidCoverage) {
  const std::string name = GetParam();
  const CoverageMission m =
      load_coverage_mission(std::string(SKYOBS_LAUNCH_DIR) + "/missions/" + name + ".yaml");
  EXPECT_EQ(m.name, name);
  EXPECT_DOUBLE_EQ(m.coverage.altitude, 150.0);
  EXPECT_DOUBLE_EQ(m.airspeed, 15.0);
  EXPECT_NEAR(m.coverage.hfov, 61.0 * kPi / 180.0, 1e-12);
  EXPECT_GE(m.coverage.overlap, 0.3);
  EXPECT_LE(m.coverage.overlap, 0.9);
  EXPECT_GE(m.coverage.turn_radius, 35.0);
  EXPECT_LE(m.coverage.turn_radius, 50.0);
  Eigen::Vector2d lo = m.area.front(), hi = m.area.front();
  for (const auto& p : m.area) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector2d extent = hi - lo;
  EXPECT_GE(extent.maxCoeff(), 500.0);
  EXPECT_LE(extent.maxCoeff(), 5000.0);
  const CoveragePlan plan = plan_coverage(m.area, m.coverage);
  skyobs::coverage::testing::expect_valid_coverage(m.area, m.coverage, plan, 25.0);
  RecordProperty("path_length_m", std::to_string(plan.length()));
  RecordProperty("legs", std::to_string(plan.legs.size()));
}

INSTANTIATE_TEST_SUITE_P(LaunchMissions, CropMission,
                         ::testing::Values("crop_boustrophedon", "crop_hammer", "crop_ring",
                                           "crop_l_shape", "crop_irregular"));

TEST(CoverageMissionTest, TheRingIsFourKilometresAcrossAndItsLoopIsFlown) {
  const CoverageMission m =
      load_coverage_mission(std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_ring.yaml");
  const CoveragePlan plan = plan_coverage(m.area, m.coverage);
  double r_min = 1e9, r_max = 0.0;
  for (const auto& leg : plan.legs) {
    r_min = std::min({r_min, leg.start.norm(), leg.end.norm()});
    r_max = std::max({r_max, leg.start.norm(), leg.end.norm()});
  }
  EXPECT_GT(r_max, 1900.0);      // legs reach the outer circle (radius 2 km) ...
  EXPECT_LT(r_min, 1650.0);      // ... and the inner one (1.55 km)
  EXPECT_GT(plan.num_cells, 2);  // the sweep splits the ring: its two sides are cells
}

TEST(CoverageMissionTest, NamesTheFileAndKeyOfBadValues) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_coverage_mission_test";
  fs::create_directories(dir);
  std::ofstream(dir / "noarea.yaml") << "mission: x\n";
  EXPECT_THROW(load_coverage_mission((dir / "noarea.yaml").string()), std::runtime_error);
  std::ofstream(dir / "badpt.yaml") << "area: [[0, 0], [1, 2, 3], [4, 4]]\n";
  try {
    load_coverage_mission((dir / "badpt.yaml").string());
    FAIL() << "accepted a 3-number vertex";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("area[1]"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "overlap.yaml")
      << "area: [[0, 0], [100, 0], [0, 100]]\ncoverage: {overlap: 1.5}\n";
  try {
    load_coverage_mission((dir / "overlap.yaml").string());
    FAIL() << "accepted overlap 1.5";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
  }
}

}  // namespace
