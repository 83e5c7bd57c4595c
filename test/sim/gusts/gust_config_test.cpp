// SPDX-License-Identifier: MIT
// The `gusts:` section of a crop mission file (read_gust_params).
#include "skyobs/sim/gusts/gust_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::sim::gusts {
namespace {

using ::testing::HasSubstr;

constexpr double kAltitude = 150.0;  // [m] the crop missions'

VonKarmanParams read(const std::string& text) {
  return config::read_text(text, "m.yaml", [](config::Section& top) {
    config::Section gusts = top.section("gusts");
    return read_gust_params(gusts, kAltitude);
  });
}

std::string error_of(const std::string& text) {
  try {
    read(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GustConfigTest, LowAltitudeExplicitOrCalm) {
  const VonKarmanParams low = read("gusts: {w20: 7.7}\n");
  const VonKarmanParams expected = VonKarmanParams::low_altitude(kAltitude, 7.7);
  const VonKarmanParams given = read("gusts: {sigma: [1.5, 1.25, 0.5], length: [300, 300, 150]}\n");
  const VonKarmanParams calm = read("");
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(low.sigma[c], expected.sigma[c]);
    EXPECT_EQ(low.length[c], expected.length[c]);
    EXPECT_EQ(calm.sigma[c], 0.0);
  }
  EXPECT_EQ(given.sigma[1], 1.25);
  EXPECT_EQ(given.length[2], 150.0);
  EXPECT_EQ(read("gusts:\n").sigma[0], 0.0);  // a section without a value: calm as well
}

// An unknown, a malformed, an out-of-range and a missing key, each named with the file and
// the section.
TEST(GustConfigTest, ErrorsNameTheFileSectionAndKey) {
  EXPECT_EQ(error_of("gusts: {w02: 7.7}\n"),
            "m.yaml: gusts.w02: unknown key (known: length, sigma, w20)");
  EXPECT_EQ(error_of("gusts: {w20: light}\n"),
            "m.yaml: gusts.w20: malformed value 'light', expected a number");
  EXPECT_EQ(error_of("gusts: {w20: -1}\n"), "m.yaml: gusts.w20: -1, expected >= 0");
  EXPECT_EQ(error_of("gusts: {sigma: [1, 1, 1], length: [300, 0, 150]}\n"),
            "m.yaml: gusts.length[1]: 0, expected > 0");
  EXPECT_EQ(error_of("gusts: {sigma: [1, -1, 1], length: [300, 300, 150]}\n"),
            "m.yaml: gusts.sigma[1]: -1, expected >= 0");
  EXPECT_EQ(error_of("gusts: {sigma: [1, 1], length: [300, 300, 150]}\n"),
            "m.yaml: gusts.sigma: 2 values, expected 3 (u, v, w)");
  EXPECT_EQ(error_of("gusts: {sigma: [1, 1, 1]}\n"),
            "m.yaml: gusts.length: missing key ([Lu, Lv, Lw] in m, with sigma; or w20)");
  EXPECT_EQ(error_of("gusts: {}\n"),
            "m.yaml: gusts.sigma: missing key ([su, sv, sw] in m/s, with length; or w20)");
  EXPECT_EQ(error_of("gusts: {w20: 7.7, sigma: [1, 1, 1]}\n"),
            "m.yaml: gusts.sigma: not with w20: the turbulence is w20 (MIL-F-8785C low "
            "altitude), or sigma and length");
  EXPECT_EQ(error_of("gusts: [7.7]\n"), "m.yaml: gusts: expected a mapping, got '[7.7]'");
  // The low-altitude model holds to 1000 ft.
  EXPECT_THAT(config::read_text("gusts: {w20: 7.7}\n", "m.yaml",
                                [](config::Section& top) {
                                  try {
                                    config::Section gusts = top.section("gusts");
                                    read_gust_params(gusts, 400.0);
                                  } catch (const std::invalid_argument& e) {
                                    return std::string(e.what());
                                  }
                                  return std::string("(no error)");
                                }),
              HasSubstr("m.yaml: gusts.w20: VonKarmanParams::low_altitude: altitude 400"));
}

}  // namespace
}  // namespace skyobs::sim::gusts
