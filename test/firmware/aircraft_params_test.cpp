// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_params.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::firmware {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AircraftParamsTest, DefaultsAreTable11) {
  const AircraftParams p = AircraftParams::Mako();
  EXPECT_EQ(p.wing_span, 1.288);
  EXPECT_EQ(p.wing_area, 0.27);
  EXPECT_EQ(p.aspect_ratio, 6.14);
  EXPECT_EQ(p.cruise_airspeed, 15.0);
  EXPECT_EQ(p.min_airspeed, 12.0);
  EXPECT_EQ(p.max_airspeed, 25.0);
  EXPECT_EQ(p.propulsion_efficiency, 0.45);
  EXPECT_EQ(p.max_lift_coefficient, 0.4);
  EXPECT_EQ(p.profile_drag_coefficient, 0.0233);
  EXPECT_EQ(p.oswald_efficiency, 0.93);
  EXPECT_EQ(p.mass, 0.9);
  EXPECT_EQ(p.gravity, 9.81);
  EXPECT_EQ(p.air_density, 1.225);
  EXPECT_NO_THROW(p.Validate());
  // Table 1.1 is self-consistent: AR = B^2 / S to 3 digits.
  EXPECT_NEAR(p.wing_span * p.wing_span / p.wing_area, p.aspect_ratio, 0.01);
}

TEST(AircraftParamsTest, ValidateNamesFieldValueAndExpectation) {
  AircraftParams p;
  p.mass = -1.0;
  EXPECT_THAT(ErrorOf([&] { p.Validate(); }), HasSubstr("AircraftParams.mass = -1: expected > 0"));
  p = AircraftParams{};
  p.propulsion_efficiency = 1.5;
  EXPECT_THAT(ErrorOf([&] { p.Validate(); }), HasSubstr("propulsion_efficiency = 1.5"));
  p = AircraftParams{};
  p.air_density = std::nan("");
  EXPECT_THAT(ErrorOf([&] { p.Validate(); }), HasSubstr("air_density = nan: expected a finite"));
  // Below the stall speed (11.55 m/s for the Mako) n_max < 1: no turn, no pull-up.
  p = AircraftParams{};
  p.min_airspeed = 11.0;
  EXPECT_THAT(ErrorOf([&] { p.Validate(); }), HasSubstr("stall speed"));
  p = AircraftParams{};
  p.max_input_power = -2.0;
  EXPECT_THAT(ErrorOf([&] { p.Validate(); }), HasSubstr("max_input_power = -2"));
  EXPECT_THROW(AircraftModel{p}, std::invalid_argument);
}

TEST(AircraftParamsTest, YamlOverridesSomeKeysAndKeepsDefaults) {
  // Thinner air raises the stall speed to 12.79 m/s: V_min must follow.
  const YAML::Node n = YAML::Load("air_density: 1.0\nmax_input_power: 80\nmin_airspeed: 13\n");
  const AircraftParams p = AircraftParamsFromYaml(n, "test");
  EXPECT_EQ(p.air_density, 1.0);
  EXPECT_EQ(p.max_input_power, 80.0);
  EXPECT_EQ(p.min_airspeed, 13.0);
  EXPECT_EQ(p.mass, 0.9);
  EXPECT_THAT(ErrorOf([] { AircraftParamsFromYaml(YAML::Load("air_density: 1.0"), "t"); }),
              HasSubstr("stall speed"));
  // Thinner air: larger C_L and smaller n_max at the same airspeed.
  EXPECT_GT(AircraftModel(p).LiftCoefficient(15.0), AircraftModel({}).LiftCoefficient(15.0));
}

TEST(AircraftParamsTest, YamlErrorsNameThePlace) {
  EXPECT_THAT(ErrorOf([] { AircraftParamsFromYaml(YAML::Load("mas: 1"), "m.yaml: aircraft"); }),
              HasSubstr("m.yaml: aircraft: unknown key 'mas'"));
  EXPECT_THAT(
      ErrorOf([] { AircraftParamsFromYaml(YAML::Load("mass: heavy"), "m.yaml: aircraft"); }),
      HasSubstr("m.yaml: aircraft.mass: expected a number, got 'heavy'"));
  EXPECT_THAT(ErrorOf([] { AircraftParamsFromYaml(YAML::Load("mass: 0"), "m.yaml: aircraft"); }),
              HasSubstr("m.yaml: aircraft: AircraftParams.mass = 0"));
  EXPECT_THAT(ErrorOf([] { AircraftParamsFromYaml(YAML::Load("[1, 2]"), "m.yaml: aircraft"); }),
              HasSubstr("expected a map"));
}

TEST(AircraftParamsTest, LoadsTheAircraftSectionOfAFile) {
  const std::string path = ::testing::TempDir() + "aircraft_params_test.yaml";
  {
    std::ofstream f(path);
    f << "mission: cloud\naircraft:\n  mass: 1.1\n  min_airspeed: 13\n  battery_energy: 50000\n";
  }
  const AircraftParams p = LoadAircraftParams(path);
  EXPECT_EQ(p.mass, 1.1);
  EXPECT_EQ(p.battery_energy, 50000.0);
  std::remove(path.c_str());
  EXPECT_THAT(ErrorOf([&] { LoadAircraftParams(path); }), HasSubstr(path));
}

}  // namespace
}  // namespace skyobs::firmware
