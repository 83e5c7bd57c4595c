// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_mission.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "coverage_checks.hpp"
#include "skyobs/config/yaml_section.hpp"
#include "skyobs/math/constants.hpp"

namespace {

using skyobs::config::Section;
using skyobs::coverage::CoverageMission;
using skyobs::coverage::CoveragePlan;
using skyobs::coverage::plan_coverage;
using skyobs::coverage::read_coverage_mission;

using skyobs::math::kPi;

// The coverage part of a launch crop mission. The file's other keys are the other parts'
// (test/sim/missions/crop reads the whole file); they are handed over unread here.
CoverageMission load_coverage_mission(const std::string& path) {
  return skyobs::config::read_file(path, [](Section& top) {
    const CoverageMission m = read_coverage_mission(top);
    for (const char* other : {"seed", "ground", "gusts", "aircraft", "slam"}) top.take(other);
    Section camera = top.section("camera");
    for (const char* other : {"rate_hz", "colour"}) camera.take(other);
    return m;
  });
}

// The message reading "m.yaml", holding `text`, fails with.
std::string error_of(const std::string& text) {
  try {
    skyobs::config::read_text(text, "m.yaml", read_coverage_mission);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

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

TEST(CoverageMissionTest, ReadsTheCoverageAndTheCamerasFootprint) {
  const CoverageMission m = skyobs::config::read_text(
      "mission: x\narea: [[0, 0], [100, 0], [0, 100]]\n"
      "coverage: {altitude: 120, airspeed: 14, overlap: 0.7, turn_radius: 45,"
      " sweep_angle_deg: 90}\ncamera: {width: 640, height: 480, hfov_deg: 50}\n",
      "m.yaml", read_coverage_mission);
  EXPECT_EQ(m.name, "x");
  ASSERT_EQ(m.area.size(), 3u);
  EXPECT_EQ(m.area[1], Eigen::Vector2d(100, 0));
  EXPECT_EQ(m.coverage.altitude, 120.0);
  EXPECT_EQ(m.airspeed, 14.0);
  EXPECT_EQ(m.coverage.overlap, 0.7);
  EXPECT_EQ(m.coverage.turn_radius, 45.0);
  EXPECT_DOUBLE_EQ(m.coverage.sweep_angle, kPi / 2);
  EXPECT_EQ(m.coverage.width_px, 640);
  EXPECT_EQ(m.coverage.height_px, 480);
  EXPECT_DOUBLE_EQ(m.coverage.hfov, 50.0 * kPi / 180.0);
  // Without the sections: the thesis' values, the sweep chosen by the planner.
  const CoverageMission d = skyobs::config::read_text("area: [[0, 0], [100, 0], [0, 100]]\n",
                                                      "m.yaml", read_coverage_mission);
  EXPECT_EQ(d.coverage.altitude, skyobs::coverage::CoverageConfig{}.altitude);
  EXPECT_TRUE(std::isnan(d.coverage.sweep_angle));
}

// Each section: a missing, an unknown, a malformed and an out-of-range key, named with the
// file and the section.
TEST(CoverageMissionTest, NamesTheFileSectionAndKeyOfBadValues) {
  const std::string area = "area: [[0, 0], [100, 0], [0, 100]]\n";
  // area
  EXPECT_EQ(error_of("mission: x\n"),
            "m.yaml: area: missing key ([[x, y], ...], the vertices of the area to map [m])");
  EXPECT_EQ(error_of("area: [[0, 0], [1, 2, 3], [4, 4]]\n"),
            "m.yaml: area[1]: malformed value '[1, 2, 3]', expected [x, y] (2 numbers)");
  EXPECT_EQ(error_of("area: [[0, 0], [1, .nan], [4, 4]]\n"),
            "m.yaml: area[1][1]: .nan, expected a finite number");
  EXPECT_EQ(error_of("area: [[0, 0], [1, 1]]\n"),
            "m.yaml: area: 2 vertices, expected at least 3 [x, y]");
  EXPECT_EQ(error_of("area: {x: 0}\n"), "m.yaml: area: expected a list, got '{x: 0}'");
  // top level
  EXPECT_EQ(error_of(area + "mission: [x]\n"),
            "m.yaml: mission: malformed value '[x]', expected a string");
  EXPECT_THAT(error_of(area + "misson: x\n"),
              ::testing::HasSubstr("m.yaml: misson: unknown key (known: area, camera, coverage, "
                                   "mission)"));
  // coverage
  EXPECT_EQ(error_of(area + "coverage: {overlap: 1.5}\n"),
            "m.yaml: coverage.overlap: 1.5, expected in [0, 0.95]");
  EXPECT_EQ(error_of(area + "coverage: {turn_radius: wide}\n"),
            "m.yaml: coverage.turn_radius: malformed value 'wide', expected a number");
  EXPECT_EQ(error_of(area + "coverage: {airspeed: 0}\n"),
            "m.yaml: coverage.airspeed: 0, expected > 0");
  EXPECT_EQ(error_of(area + "coverage: {altitude: 150, altitute: 120}\n"),
            "m.yaml: coverage.altitute: unknown key (known: airspeed, altitude, overlap, "
            "sweep_angle_deg, turn_radius)");
  // camera (the footprint's keys; the camera's other keys are sim/camera's)
  EXPECT_EQ(error_of(area + "camera: {hfov_deg: 180}\n"),
            "m.yaml: camera.hfov_deg: 180, expected in (0, 180)");
  EXPECT_EQ(error_of(area + "camera: {width: 8.5}\n"),
            "m.yaml: camera.width: malformed value '8.5', expected an integer");
  EXPECT_EQ(error_of(area + "camera: {widht: 800}\n"),
            "m.yaml: camera.widht: unknown key (known: height, hfov_deg, width)");
}

}  // namespace
