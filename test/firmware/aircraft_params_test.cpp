// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_params.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::firmware {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AircraftParamsTest, DefaultsAreTable11) {
  const AircraftParams p = AircraftParams::mako();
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
  EXPECT_NO_THROW(p.validate());
  // Table 1.1 is self-consistent: AR = B^2 / S to 3 digits.
  EXPECT_NEAR(p.wing_span * p.wing_span / p.wing_area, p.aspect_ratio, 0.01);
}

TEST(AircraftParamsTest, ValidateNamesFieldValueAndExpectation) {
  AircraftParams p;
  p.mass = -1.0;
  EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr("AircraftParams.mass = -1: expected > 0"));
  p = AircraftParams{};
  p.propulsion_efficiency = 1.5;
  EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr("propulsion_efficiency = 1.5"));
  p = AircraftParams{};
  p.air_density = std::nan("");
  EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr("air_density = nan: expected a finite"));
  // Below the stall speed (11.55 m/s for the Mako) n_max < 1: no turn, no pull-up.
  p = AircraftParams{};
  p.min_airspeed = 11.0;
  EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr("stall speed"));
  p = AircraftParams{};
  p.max_input_power = -2.0;
  EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr("max_input_power = -2"));
  EXPECT_THROW(AircraftModel{p}, std::invalid_argument);
}

// The `aircraft:` section of the mission file "m.yaml" holding `text`.
AircraftParams from_yaml(const std::string& text) {
  return config::read_text(text, "m.yaml", [](config::Section& top) {
    config::Section aircraft = top.section("aircraft");
    return read_aircraft_params(aircraft);
  });
}

TEST(AircraftParamsTest, YamlOverridesSomeKeysAndKeepsDefaults) {
  // Thinner air raises the stall speed to 12.79 m/s: V_min must follow.
  const AircraftParams p =
      from_yaml("aircraft: {air_density: 1.0, max_input_power: 80, min_airspeed: 13}\n");
  EXPECT_EQ(p.air_density, 1.0);
  EXPECT_EQ(p.max_input_power, 80.0);
  EXPECT_EQ(p.min_airspeed, 13.0);
  EXPECT_EQ(p.mass, 0.9);
  EXPECT_EQ(from_yaml("").mass, AircraftParams::mako().mass);
  // Thinner air: larger C_L and smaller n_max at the same airspeed.
  EXPECT_GT(AircraftModel(p).lift_coefficient(15.0), AircraftModel({}).lift_coefficient(15.0));
}

TEST(AircraftParamsTest, YamlErrorsNameFileSectionAndKey) {
  // An unknown key, with the known ones.
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {mas: 1}\n"); }),
              HasSubstr("m.yaml: aircraft.mas: unknown key (known: air_density, aspect_ratio, "));
  // A wrong type.
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {mass: heavy}\n"); }),
              HasSubstr("m.yaml: aircraft.mass: malformed value 'heavy', expected a number"));
  EXPECT_THAT(error_of([] { from_yaml("aircraft: [1, 2]\n"); }),
              HasSubstr("m.yaml: aircraft: expected a mapping, got '[1, 2]'"));
  // Out of the field's range, and out of the range other fields give it.
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {mass: 0}\n"); }),
              HasSubstr("m.yaml: aircraft.mass: 0, expected > 0"));
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {oswald_efficiency: 1.2}\n"); }),
              HasSubstr("m.yaml: aircraft.oswald_efficiency: 1.2, expected in (0, 1]"));
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {air_density: 1.0}\n"); }),
              HasSubstr("m.yaml: aircraft: AircraftParams.min_airspeed = 12: expected > the "
                        "stall speed"));
  EXPECT_THAT(error_of([] { from_yaml("aircraft: {max_airspeed: 14}\n"); }),
              HasSubstr("m.yaml: aircraft: AircraftParams.max_airspeed = 14: expected >= "
                        "cruise_airspeed = 15"));
}

TEST(AircraftParamsTest, LoadsAnAircraftFile) {
  const std::string path = ::testing::TempDir() + "aircraft_params_test.yaml";
  {
    std::ofstream f(path);
    f << "aircraft:\n  mass: 1.1\n  min_airspeed: 13\n  battery_energy: 50000\n";
  }
  const AircraftParams p = load_aircraft_params(path);
  EXPECT_EQ(p.mass, 1.1);
  EXPECT_EQ(p.battery_energy, 50000.0);
  // The file holds the aircraft alone.
  {
    std::ofstream f(path);
    f << "mission: cloud\naircraft: {mass: 1.1, min_airspeed: 13}\n";
  }
  EXPECT_THAT(error_of([&] { load_aircraft_params(path); }),
              HasSubstr(path + ": mission: unknown key (known: aircraft)"));
  std::remove(path.c_str());
  EXPECT_THAT(error_of([&] { load_aircraft_params(path); }), HasSubstr(path + ": cannot read"));
}

}  // namespace
}  // namespace skyobs::firmware
