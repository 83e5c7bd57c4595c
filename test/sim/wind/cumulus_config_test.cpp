// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/cumulus_config.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace skyobs::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

CumulusConfig parse(const std::string& text) {
  return cumulus_config_from_yaml(YAML::Load(text), "mission.yaml");
}

// The message of the std::invalid_argument thrown by parse(text).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(CumulusConfigTest, OnlySeedGivesTheDefaults) {
  const CumulusConfig c = parse("{seed: 9}");
  const CumulusConfig d;
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.mean_wind, d.mean_wind);
  EXPECT_EQ(c.ring_exponent, d.ring_exponent);
  EXPECT_FALSE(c.use_explicit_thermals);
  EXPECT_EQ(c.random_thermals.count, d.random_thermals.count);
  EXPECT_EQ(c.turbulence.sigma, d.turbulence.sigma);
  EXPECT_EQ(c.turbulence.num_shells, d.turbulence.num_shells);
}

TEST(CumulusConfigTest, ReadsEveryKey) {
  const CumulusConfig c = parse(R"(
seed: 12345678901234
mean_wind: [2.5, -1]
ring_exponent: 3
thermals:
  - {x: 10, y: -20, radius: 180, peak_w: 5, z_center: 900, half_height: 250,
     rise_speed: 1, t_birth: 5, growth_time: 30, mature_time: 0, decay_time: 40}
  - {radius: 120}
random_thermals: {count: 5, center: [100, 200], spread_radius: 900, min_spacing: 50,
                  first_at_center: false,
                  radius: [100, 110], peak_w: [1, 2], z_center: [500, 600],
                  half_height: [200, 210], rise_speed: [0, 0.1], t_birth: [0, 1],
                  growth_time: [10, 11], mature_time: [0, 1], decay_time: [20, 21]}
turbulence: {sigma: 0.7, length_scale: 50, min_wavelength: 5, max_wavelength: 500,
             num_shells: 8, modes_per_shell: 2, correlation_time: .inf}
)");
  EXPECT_EQ(c.seed, 12345678901234u);
  EXPECT_EQ(c.mean_wind, Eigen::Vector2d(2.5, -1.0));
  EXPECT_EQ(c.ring_exponent, 3.0);
  ASSERT_TRUE(c.use_explicit_thermals);
  ASSERT_EQ(c.thermals.size(), 2u);
  const ThermalParams& a = c.thermals[0];
  EXPECT_EQ(a.x, 10.0);
  EXPECT_EQ(a.y, -20.0);
  EXPECT_EQ(a.radius, 180.0);
  EXPECT_EQ(a.peak_w, 5.0);
  EXPECT_EQ(a.z_center, 900.0);
  EXPECT_EQ(a.half_height, 250.0);
  EXPECT_EQ(a.rise_speed, 1.0);
  EXPECT_EQ(a.t_birth, 5.0);
  EXPECT_EQ(a.growth_time, 30.0);
  EXPECT_EQ(a.mature_time, 0.0);
  EXPECT_EQ(a.decay_time, 40.0);
  EXPECT_EQ(c.thermals[1].radius, 120.0);
  EXPECT_EQ(c.thermals[1].peak_w, ThermalParams{}.peak_w);
  EXPECT_EQ(c.random_thermals.count, 5);
  EXPECT_EQ(c.random_thermals.center, Eigen::Vector2d(100, 200));
  EXPECT_EQ(c.random_thermals.spread_radius, 900.0);
  EXPECT_EQ(c.random_thermals.min_spacing, 50.0);
  EXPECT_FALSE(c.random_thermals.first_at_center);
  EXPECT_EQ(c.random_thermals.radius.min, 100.0);
  EXPECT_EQ(c.random_thermals.radius.max, 110.0);
  EXPECT_EQ(c.random_thermals.decay_time.max, 21.0);
  EXPECT_EQ(c.turbulence.sigma, 0.7);
  EXPECT_EQ(c.turbulence.length_scale, 50.0);
  EXPECT_EQ(c.turbulence.min_wavelength, 5.0);
  EXPECT_EQ(c.turbulence.max_wavelength, 500.0);
  EXPECT_EQ(c.turbulence.num_shells, 8);
  EXPECT_EQ(c.turbulence.modes_per_shell, 2);
  EXPECT_TRUE(std::isinf(c.turbulence.correlation_time));
}

TEST(CumulusConfigTest, ToYamlRoundTrips) {
  CumulusConfig c = parse("{seed: 4, mean_wind: [0.1, 0.2], thermals: [{x: 1.0000000000000002}]}");
  c.turbulence.correlation_time = 33.3;
  const CumulusConfig back = parse(YAML::Dump(YAML::Load(to_yaml(c))["wind_field"]));
  EXPECT_EQ(back.seed, c.seed);
  EXPECT_EQ(back.mean_wind, c.mean_wind);
  ASSERT_TRUE(back.use_explicit_thermals);
  EXPECT_EQ(back.thermals[0].x, 1.0000000000000002);
  EXPECT_EQ(back.turbulence.correlation_time, 33.3);
  EXPECT_EQ(back.random_thermals.t_birth.min, c.random_thermals.t_birth.min);
  EXPECT_EQ(back.random_thermals.first_at_center, c.random_thermals.first_at_center);

  // Frozen turbulence (.inf) survives the trip too.
  c.turbulence.correlation_time = std::numeric_limits<double>::infinity();
  const CumulusConfig frozen = parse(YAML::Dump(YAML::Load(to_yaml(c))["wind_field"]));
  EXPECT_TRUE(std::isinf(frozen.turbulence.correlation_time));
}

TEST(CumulusConfigTest, MissingSeedIsAnError) {
  EXPECT_THAT(error_of("{ring_exponent: 2}"),
              AllOf(HasSubstr("mission.yaml"), HasSubstr("wind_field.seed"), HasSubstr("missing")));
  EXPECT_THAT(error_of("{seed: -3}"), AllOf(HasSubstr("wind_field.seed"), HasSubstr("'-3'")));
  EXPECT_THAT(error_of("{seed: one}"), HasSubstr("wind_field.seed"));
}

TEST(CumulusConfigTest, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_THAT(error_of("{seed: 1, turbulance: {sigma: 1}}"),
              AllOf(HasSubstr("wind_field.turbulance"), HasSubstr("unknown key")));
  EXPECT_THAT(error_of("{seed: 1, turbulence: {sigma: 1, length: 3}}"),
              AllOf(HasSubstr("wind_field.turbulence.length"), HasSubstr("unknown key")));
  EXPECT_THAT(error_of("{seed: 1, thermals: [{x: 0}, {radius: 1, rad: 2}]}"),
              HasSubstr("mission.yaml: wind_field.thermals[1].rad: unknown key (known: "
                        "decay_time, growth_time, half_height, mature_time, peak_w, radius, "
                        "rise_speed, t_birth, x, y, z_center)"));
  EXPECT_THAT(error_of("{seed: 1, random_thermals: {cont: 3}}"),
              HasSubstr("mission.yaml: wind_field.random_thermals.cont: unknown key"));
  // A typo is told before a value out of range, which it may explain.
  EXPECT_THAT(error_of("{seed: 1, ring_exponent: 9, ring_exponnent: 2}"),
              HasSubstr("wind_field.ring_exponnent: unknown key"));
}

TEST(CumulusConfigTest, MalformedValuesAreErrorsNamingTheKey) {
  EXPECT_THAT(error_of("{seed: 1, turbulence: {sigma: abc}}"),
              HasSubstr("mission.yaml: wind_field.turbulence.sigma: malformed value 'abc', "
                        "expected a number"));
  EXPECT_THAT(error_of("{seed: 1, turbulence: {num_shells: 2.5}}"),
              HasSubstr("mission.yaml: wind_field.turbulence.num_shells: malformed value '2.5', "
                        "expected an integer"));
  EXPECT_THAT(error_of("{seed: 1, mean_wind: [1, 2, 3]}"),
              AllOf(HasSubstr("wind_field.mean_wind"), HasSubstr("2 numbers")));
  EXPECT_THAT(error_of("{seed: 1, random_thermals: {radius: 5}}"),
              AllOf(HasSubstr("wind_field.random_thermals.radius"), HasSubstr("[min, max]")));
  EXPECT_THAT(error_of("{seed: 1, thermals: {x: 1}}"),
              AllOf(HasSubstr("wind_field.thermals"), HasSubstr("list")));
  // No value is not an empty list (which means no thermals): it is refused.
  EXPECT_THAT(error_of("{seed: 1, thermals: }"),
              HasSubstr("wind_field.thermals: expected a list, got 'null'"));
  EXPECT_THAT(error_of("{seed: 1, thermals: [3]}"),
              HasSubstr("wind_field.thermals[0]: expected a mapping, got '3'"));
  EXPECT_THAT(error_of("{seed: 1, turbulence: 0.4}"),
              HasSubstr("wind_field.turbulence: expected a mapping, got '0.4'"));
  EXPECT_THAT(error_of("[1, 2]"), AllOf(HasSubstr("wind_field"), HasSubstr("mapping")));
  EXPECT_THAT(
      error_of("{seed: 1, random_thermals: {first_at_center: maybe}}"),
      AllOf(HasSubstr("wind_field.random_thermals.first_at_center"), HasSubstr("true or false")));
}

TEST(CumulusConfigTest, OutOfRangeValuesAreErrorsNamingKeyValueAndRange) {
  EXPECT_THAT(error_of("{seed: 1, ring_exponent: 7}"),
              AllOf(HasSubstr("wind_field.ring_exponent"), HasSubstr("7"), HasSubstr("[1, 4]")));
  EXPECT_THAT(error_of("{seed: 1, thermals: [{}, {radius: -5}]}"),
              AllOf(HasSubstr("wind_field.thermals[1].radius"), HasSubstr("-5")));
  EXPECT_THAT(error_of("{seed: 1, turbulence: {sigma: -0.1}}"),
              HasSubstr("wind_field.turbulence.sigma"));
  EXPECT_THAT(error_of("{seed: 1, turbulence: {min_wavelength: 100, max_wavelength: 50}}"),
              HasSubstr("wind_field.turbulence.max_wavelength"));
  EXPECT_THAT(error_of("{seed: 1, turbulence: {correlation_time: 0}}"),
              HasSubstr("wind_field.turbulence.correlation_time"));
  EXPECT_THAT(error_of("{seed: 1, random_thermals: {peak_w: [5, 4]}}"),
              AllOf(HasSubstr("wind_field.random_thermals.peak_w"), HasSubstr("min > max")));
  EXPECT_THAT(error_of("{seed: 1, random_thermals: {count: 40}}"),
              HasSubstr("wind_field.random_thermals.count"));
  EXPECT_THAT(error_of("{seed: 1, mean_wind: [.nan, 0]}"), HasSubstr("wind_field.mean_wind[0]"));
}

TEST(CumulusConfigTest, ValidateChecksStructsBuiltInCode) {
  CumulusConfig c;
  c.use_explicit_thermals = true;
  c.thermals.resize(1);
  c.thermals[0].growth_time = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("wind_field.thermals[0].growth_time"));
  }
  EXPECT_NO_THROW(validate(CumulusConfig{}));
}

}  // namespace
}  // namespace skyobs::sim
