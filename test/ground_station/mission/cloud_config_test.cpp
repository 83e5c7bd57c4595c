// SPDX-License-Identifier: MIT
#include "skyobs/mission/cloud_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace skyobs::mission {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr const char* kWind = "wind_field: {seed: 1}\n";

CloudMissionConfig parse(const std::string& text) {
  return cloud_mission_config_from_yaml(text, "test.yaml", ".");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CloudConfigTest, ShippedMissionIsTheThesisSetup) {
  const CloudMissionConfig c =
      load_cloud_mission_config(std::string(SKYOBS_SOURCE_DIR) + "/launch/missions/cloud.yaml");
  EXPECT_EQ(c.num_uavs, 3);
  EXPECT_EQ(c.duration_s, 300.0);
  EXPECT_EQ(c.scenario, Scenario::kAll);
  EXPECT_EQ(c.box_center, Eigen::Vector3d(0, 0, 1000));
  EXPECT_EQ(c.box_size, Eigen::Vector3d(400, 400, 20));
  EXPECT_EQ(c.start_position, Eigen::Vector3d(0, 0, 800));
  EXPECT_TRUE(c.headings_rad.empty());  // random
  EXPECT_EQ(c.horizon_slices, 20);
  EXPECT_EQ(c.dt_s, 1.0);
  EXPECT_EQ(c.replan_period_s, 10.0);
  EXPECT_EQ(c.airspeed, 15.0);
  EXPECT_EQ(c.random_samples, 200);
  EXPECT_EQ(c.spsa_iterations, 400);
  EXPECT_EQ(c.sample_noise, 0.25);
  EXPECT_EQ(c.retention_h_tol, 0.1);
  EXPECT_EQ(c.retention_min_age_s, 60.0);
  EXPECT_EQ(c.max_samples, 400);  // the live station's budget; never reached in 300 s
  EXPECT_EQ(c.log_length_scale_bounds, Eigen::Vector2d(0, 5));
  EXPECT_EQ(c.log_sigma_bounds, Eigen::Vector2d(-10, 10));
}

TEST(CloudConfigTest, ErrorsNameTheFileAndTheKey) {
  EXPECT_THAT(
      error_of(std::string("planner: {spsa_iteration: 3}\n") + kWind),
      AllOf(HasSubstr("test.yaml"), HasSubstr("planner.spsa_iteration"), HasSubstr("unknown key")));
  EXPECT_THAT(error_of(std::string("duration: soon\n") + kWind),
              AllOf(HasSubstr("duration"), HasSubstr("malformed")));
  EXPECT_THAT(error_of(std::string("uavs: 0\n") + kWind), HasSubstr("uavs"));
  EXPECT_THAT(error_of(std::string("mapper: {retention_h_tol: 1.5}\n") + kWind),
              HasSubstr("mapper.retention_h_tol"));
  EXPECT_THAT(error_of(std::string("mapper: {max_samples: 5}\n") + kWind),
              AllOf(HasSubstr("mapper.max_samples"), HasSubstr("0 (no cap) or >= 10")));
  EXPECT_THAT(error_of(std::string("sampling: {mode: perfect}\n") + kWind),
              HasSubstr("sampling.mode"));
  EXPECT_THAT(error_of(std::string("scenario: greedy\n") + kWind), HasSubstr("scenario"));
  EXPECT_THAT(error_of(std::string("box: {size: [1, 2]}\n") + kWind), HasSubstr("box.size"));
  EXPECT_THAT(error_of(std::string("uavs: 2\nstart: {headings: [0, 90, 180]}\n") + kWind),
              HasSubstr("start.headings"));
  EXPECT_THAT(error_of(std::string("planner: {replan_period: 30}\n") + kWind),
              HasSubstr("planner.replan_period"));
  EXPECT_THAT(error_of("seed: 1\n"), HasSubstr("wind_field"));
  EXPECT_THAT(error_of("seed: [1\n"), HasSubstr("not valid YAML"));
  EXPECT_THROW(load_cloud_mission_config("/nonexistent/cloud.yaml"), std::invalid_argument);
}

// Every section: an unknown key, a wrong type and an out-of-range value, each named with the
// file and its section path.
TEST(CloudConfigTest, EverySectionNamesItsKeys) {
  const std::string w = kWind;
  // Top level.
  EXPECT_THAT(error_of("uav: 2\n" + w), HasSubstr("test.yaml: uav: unknown key (known: "));
  EXPECT_THAT(error_of("seed: -1\n" + w),
              HasSubstr("test.yaml: seed: malformed value '-1', expected an integer >= 0"));
  EXPECT_THAT(error_of("duration: 0\n" + w),
              HasSubstr("test.yaml: duration: 0, expected in (0, 86400] s"));
  EXPECT_THAT(error_of("wind_field:\n"), HasSubstr("test.yaml: wind_field: missing section"));
  // box
  EXPECT_THAT(error_of("box: {centre: [0, 0, 0]}\n" + w),
              HasSubstr("test.yaml: box.centre: unknown key (known: center, size)"));
  EXPECT_THAT(error_of("box: {size: [1, 2]}\n" + w),
              HasSubstr("test.yaml: box.size: malformed value '[1, 2]', expected [x, y, z] (3 "
                        "numbers)"));
  EXPECT_THAT(error_of("box: {size: [1, 0, 2]}\n" + w), HasSubstr("test.yaml: box: "));
  // start
  EXPECT_THAT(error_of("start: {heading: random}\n" + w),
              HasSubstr("test.yaml: start.heading: unknown key (known: headings, position)"));
  EXPECT_THAT(error_of("start: {headings: north}\n" + w),
              HasSubstr("test.yaml: start.headings: malformed value 'north', expected random or "
                        "[deg, ...], one per UAV"));
  EXPECT_THAT(error_of("start: {position: [0, 0, .inf]}\n" + w),
              HasSubstr("test.yaml: start.position[2]: .inf, expected a finite number"));
  // planner
  EXPECT_THAT(error_of("planner: {dt: fast}\n" + w),
              HasSubstr("test.yaml: planner.dt: malformed value 'fast', expected a number"));
  EXPECT_THAT(error_of("planner: {horizon_slices: 300, replan_period: 10}\n" + w),
              HasSubstr("test.yaml: planner.horizon_slices: 300, expected in [1, 200]"));
  // mapper
  EXPECT_THAT(error_of("mapper: {restart: 1}\n" + w),
              HasSubstr("test.yaml: mapper.restart: unknown key (known: "));
  EXPECT_THAT(error_of("mapper: {restarts: 1.5}\n" + w),
              HasSubstr("test.yaml: mapper.restarts: malformed value '1.5', expected an integer"));
  EXPECT_THAT(error_of("mapper: {log_sigma_bounds: [1, -1]}\n" + w),
              HasSubstr("test.yaml: mapper.log_sigma_bounds: 1, expected finite, min < max"));
  // sampling
  EXPECT_THAT(error_of("sampling: {nosie: 0.1}\n" + w),
              HasSubstr("test.yaml: sampling.nosie: unknown key (known: mode, noise)"));
  EXPECT_THAT(error_of("sampling: {noise: [0.1]}\n" + w),
              HasSubstr("test.yaml: sampling.noise: malformed value '[0.1]', expected a number"));
  EXPECT_THAT(error_of("sampling: {noise: 12}\n" + w),
              HasSubstr("test.yaml: sampling.noise: 12, expected in [0, 10) m/s"));
  // A section that is not a mapping.
  EXPECT_THAT(error_of("planner: 3\n" + w),
              HasSubstr("test.yaml: planner: expected a mapping, got '3'"));
}

TEST(CloudConfigTest, ResolvedFileReadsBackToTheSameConfig) {
  const CloudMissionConfig a = parse(
      "seed: 42\nuavs: 2\nscenario: no-energy\nstart: {headings: [10, -45]}\n"
      "planner: {spsa_iterations: 7}\nsampling: {mode: ideal, noise: 0.3}\n"
      "mapper: {log_sigma_bounds: [-3, 4], max_samples: 250}\n"
      "wind_field: {seed: 3, mean_wind: [1.5, 0]}\n");
  const CloudMissionConfig b = parse(to_yaml(a));
  EXPECT_EQ(b.seed, 42u);
  EXPECT_EQ(b.num_uavs, 2);
  EXPECT_EQ(b.scenario, Scenario::kNoEnergy);
  ASSERT_EQ(b.headings_rad.size(), 2u);
  EXPECT_DOUBLE_EQ(b.headings_rad[1], a.headings_rad[1]);
  EXPECT_EQ(b.spsa_iterations, 7);
  EXPECT_EQ(b.sampling, Sampling::kIdeal);
  EXPECT_EQ(b.sample_noise, 0.3);
  EXPECT_EQ(b.log_sigma_bounds, Eigen::Vector2d(-3, 4));
  EXPECT_EQ(b.max_samples, 250);
  EXPECT_EQ(b.wind_field["seed"].as<int>(), 3);
  EXPECT_EQ(to_yaml(b), to_yaml(a));
}

TEST(CloudConfigTest, ScenarioNames) {
  for (Scenario s : {Scenario::kAll, Scenario::kNoInformation, Scenario::kNoEnergy}) {
    EXPECT_EQ(scenario_from_string(to_string(s)), s);
  }
  EXPECT_THROW(scenario_from_string("All"), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::mission
