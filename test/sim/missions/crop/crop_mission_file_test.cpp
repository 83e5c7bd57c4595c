// SPDX-License-Identifier: MIT
// A crop mission file read whole (load_crop_mission_file): every shipped mission loads, each
// section reaches its part, and a key no part reads is an error naming the file and section.
#include "skyobs/sim/missions/crop_mission_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "skyobs/math/constants.hpp"
#include "skyobs/sim/missions/crop_slam_config.hpp"

namespace skyobs::mission {
namespace {

using ::testing::HasSubstr;

using skyobs::math::kPi;

// A small valid mission file, with `extra` appended.
const char* const kArea = "mission: m\narea: [[0, 0], [400, 0], [400, 300], [0, 300]]\n";

CropMissionFile read(const std::string& text) {
  return config::read_text(text, "m.yaml", read_crop_mission_file);
}

std::string error_of(const std::string& extra) {
  try {
    read(kArea + extra);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

class ShippedCropMission : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedCropMission, LoadsWithTheThesisSetup) {
  const std::string name = GetParam();
  const CropMissionFile f =
      load_crop_mission_file(std::string(SKYOBS_LAUNCH_DIR) + "/missions/" + name + ".yaml");
  EXPECT_EQ(f.mission.name, name);
  EXPECT_GE(f.mission.area.size(), 4u);
  EXPECT_EQ(f.mission.coverage.altitude, 150.0);
  EXPECT_EQ(f.scene.camera.width, 800);
  EXPECT_EQ(f.scene.camera.rate_hz, 32.0);
  EXPECT_EQ(f.scene.camera.hfov, f.mission.coverage.hfov);  // the footprint is the camera's
  EXPECT_EQ(f.scene.crop_fields.seed, f.seed);
  const sim::gusts::VonKarmanParams light = sim::gusts::VonKarmanParams::low_altitude(150.0, 7.7);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(f.gusts.sigma[c], light.sigma[c]);
    EXPECT_EQ(f.gusts.length[c], light.length[c]);
  }
  EXPECT_EQ(f.aircraft.mass, firmware::AircraftParams::mako().mass);
  EXPECT_EQ(f.slam.camera.width, 800);
  EXPECT_EQ(crop_slam_settings_json(f.slam), crop_slam_settings_json(slam::SlamConfig{}));
}

INSTANTIATE_TEST_SUITE_P(LaunchMissions, ShippedCropMission,
                         ::testing::Values("crop_boustrophedon", "crop_hammer", "crop_ring",
                                           "crop_l_shape", "crop_irregular"));

TEST(CropMissionFileTest, EachSectionReachesItsPart) {
  const CropMissionFile f = read(std::string(kArea) +
                                 "seed: 12\n"
                                 "coverage: {altitude: 120, overlap: 0.7}\n"
                                 "camera: {width: 640, height: 480, hfov_deg: 50, rate_hz: 20}\n"
                                 "ground: {seed: 4, m_per_px: 0.5}\n"
                                 "gusts: {sigma: [1, 1, 0.5], length: [200, 200, 120]}\n"
                                 "aircraft: {mass: 1.0, min_airspeed: 13}\n"
                                 "slam: {orb: {fast_threshold: 15}, min_tracked: 40}\n");
  EXPECT_EQ(f.path, "m.yaml");
  EXPECT_EQ(f.seed, 12u);
  EXPECT_EQ(f.mission.coverage.altitude, 120.0);
  EXPECT_EQ(f.mission.coverage.overlap, 0.7);
  EXPECT_EQ(f.mission.coverage.width_px, 640);
  EXPECT_DOUBLE_EQ(f.mission.coverage.hfov, 50.0 * kPi / 180.0);
  EXPECT_EQ(f.scene.camera.height, 480);
  EXPECT_EQ(f.scene.camera.rate_hz, 20.0);
  EXPECT_EQ(f.scene.crop_fields.seed, 4u);
  EXPECT_EQ(f.scene.crop_fields.m_per_px, 0.5);
  EXPECT_EQ(f.gusts.length[2], 120.0);
  EXPECT_EQ(f.aircraft.mass, 1.0);
  EXPECT_EQ(f.slam.orb.fast_threshold, 15);
  EXPECT_EQ(f.slam.min_tracked, 40);
  EXPECT_EQ(f.slam.camera.width, 640);  // the scene's camera
  // The defaults: seed 1, calm air at the thesis' altitude.
  const CropMissionFile d = read(kArea);
  EXPECT_EQ(d.seed, 1u);
  EXPECT_EQ(d.gusts.sigma[0], 0.0);
}

// A key no part reads, at the top and in each section, names the file and the section.
TEST(CropMissionFileTest, AKeyNoPartReadsIsAnError) {
  EXPECT_EQ(error_of("gust: {w20: 7.7}\n"),
            "m.yaml: gust: unknown key (known: aircraft, area, camera, coverage, ground, gusts, "
            "mission, seed, slam)");
  EXPECT_THAT(error_of("coverage: {overlapp: 0.6}\n"),
              HasSubstr("m.yaml: coverage.overlapp: unknown key (known: "));
  // The camera section is read by two parts: the key either knows is known.
  EXPECT_EQ(error_of("camera: {width: 640, rate_hz: 20, colour: true}\n"), "(no error)");
  EXPECT_EQ(error_of("camera: {rate: 20}\n"),
            "m.yaml: camera.rate: unknown key (known: colour, height, hfov_deg, rate_hz, width)");
  EXPECT_THAT(error_of("ground: {seeds: 3}\n"), HasSubstr("m.yaml: ground.seeds: unknown key"));
  EXPECT_EQ(error_of("gusts: {w_20: 7.7}\n"),
            "m.yaml: gusts.w_20: unknown key (known: length, sigma, w20)");
  EXPECT_THAT(error_of("aircraft: {mas: 1}\n"), HasSubstr("m.yaml: aircraft.mas: unknown key"));
  EXPECT_THAT(error_of("slam: {orb: {features: 900}}\n"),
              HasSubstr("m.yaml: slam.orb.features: unknown key"));
}

// The top level's own keys: a wrong type, an out-of-range value, a missing area.
TEST(CropMissionFileTest, TheTopLevelsKeys) {
  EXPECT_EQ(error_of("seed: one\n"),
            "m.yaml: seed: malformed value 'one', expected an integer >= 0");
  EXPECT_EQ(error_of("seed: -4\n"), "m.yaml: seed: malformed value '-4', expected an integer >= 0");
  try {
    read("seed: 1\n");
    FAIL() << "accepted a mission without an area";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.yaml: area: missing key"));
  }
  // A section's error from the whole file: in range, with its path.
  EXPECT_EQ(error_of("coverage: {turn_radius: -40}\n"),
            "m.yaml: coverage.turn_radius: -40, expected > 0");
  EXPECT_EQ(error_of("gusts: {w20: -1}\n"), "m.yaml: gusts.w20: -1, expected >= 0");
  try {
    load_crop_mission_file("/nonexistent/crop.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/crop.yaml: cannot read the file");
  }
}

}  // namespace
}  // namespace skyobs::mission
