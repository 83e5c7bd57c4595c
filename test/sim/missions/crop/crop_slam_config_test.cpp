// SPDX-License-Identifier: MIT
// The crop missions' `slam:` section (read_crop_slam_config): what it changes, what it
// refuses.
#include "skyobs/sim/missions/crop_slam_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "skyobs/sim/missions/crop_mission_file.hpp"

namespace skyobs::mission {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const slam::PinholeCamera kCamera =
    slam::PinholeCamera::from_hfov(800, 600, 61.0 * 3.14159265358979323846 / 180.0);

// The `slam:` section of a mission file "mission.yaml" holding `text`.
slam::SlamConfig read(const std::string& text) {
  return config::read_text(text, "mission.yaml", [](config::Section& top) {
    config::Section slam_section = top.section("slam");
    return read_crop_slam_config(slam_section, kCamera);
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

TEST(CropSlamConfigTest, WithoutASectionTheDefaultsAndTheScenesCamera) {
  const slam::SlamConfig c = read("");
  const slam::SlamConfig d;
  EXPECT_EQ(c.camera.width, 800);
  EXPECT_EQ(c.camera.fx, kCamera.fx);
  EXPECT_EQ(c.loop_closer.max_correction_per_path, d.loop_closer.max_correction_per_path);
  EXPECT_EQ(c.local_mapper.fusion_neighbours, d.local_mapper.fusion_neighbours);
  EXPECT_EQ(c.orb.fast_threshold, d.orb.fast_threshold);
  EXPECT_EQ(crop_slam_settings_json(c), crop_slam_settings_json(d));
  // The shipped missions set nothing: their runs are the defaults' (README's figures).
  for (const char* name : {"boustrophedon", "hammer", "irregular", "l_shape", "ring"}) {
    const std::string path = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_" + name + ".yaml";
    EXPECT_EQ(crop_slam_settings_json(load_crop_mission_file(path).slam),
              crop_slam_settings_json(d))
        << path;
  }
}

TEST(CropSlamConfigTest, TheSectionChangesTheFieldsItNames) {
  const slam::SlamConfig c = read(
      "slam:\n"
      "  loop_closer: {max_correction_per_path: 0.003, min_pose_inliers: 90}\n"
      "  local_mapper: {fusion_neighbours: 20, bundle_adjustment: false,"
      " bundle_adjustment_max_keyframes: 30}\n"
      "  orb: {fast_threshold: 20, scale_factor: 1.25}\n"
      "  loop_closing: false\n"
      "  culling_redundancy: 0.8\n"
      "  local_map_max_keyframes: 80\n");
  EXPECT_EQ(c.loop_closer.max_correction_per_path, 0.003);
  EXPECT_EQ(c.loop_closer.min_pose_inliers, 90);
  EXPECT_EQ(c.local_mapper.fusion_neighbours, 20);
  EXPECT_FALSE(c.local_mapper.bundle_adjustment);
  EXPECT_EQ(c.orb.fast_threshold, 20);
  EXPECT_EQ(c.orb.scale_factor, 1.25f);
  EXPECT_FALSE(c.loop_closing);
  EXPECT_EQ(c.culling_redundancy, 0.8);
  EXPECT_EQ(c.local_map_max_keyframes, 80);
  EXPECT_EQ(c.local_mapper.bundle_adjustment_max_keyframes, 30);
  // What it did not name keeps its default.
  EXPECT_EQ(c.loop_closer.min_bow_matches, slam::LoopCloserConfig{}.min_bow_matches);
  EXPECT_EQ(c.orb.num_features, slam::OrbConfig{}.num_features);
  EXPECT_TRUE(c.keyframe_culling);
  // The report's record of them, nested as in the section.
  const nlohmann::json j = crop_slam_settings_json(c);
  EXPECT_EQ(j.at("loop_closer").at("max_correction_per_path").get<double>(), 0.003);
  EXPECT_EQ(j.at("local_mapper").at("fusion_neighbours").get<int>(), 20);
  EXPECT_EQ(j.at("loop_closing").get<bool>(), false);
  EXPECT_EQ(j.at("orb").at("fast_threshold").get<int>(), 20);
}

TEST(CropSlamConfigTest, ErrorsNameTheFileAndTheKey) {
  EXPECT_THAT(
      error_of("slam:\n  loop_closer: {max_corection_per_path: 0.003}\n"),
      AllOf(HasSubstr(".yaml: slam.loop_closer.max_corection_per_path"), HasSubstr("unknown key"),
            HasSubstr("max_correction_per_path")));  // the known keys are listed
  EXPECT_THAT(error_of("slam:\n  loop_closr: {max_correction_per_path: 0.003}\n"),
              AllOf(HasSubstr("slam.loop_closr"), HasSubstr("unknown key")));
  EXPECT_THAT(
      error_of("slam:\n  local_mapper: {fusion_neighbours: many}\n"),
      AllOf(HasSubstr("slam.local_mapper.fusion_neighbours"), HasSubstr("malformed value 'many'")));
  EXPECT_THAT(error_of("slam:\n  orb: 5\n"),
              AllOf(HasSubstr("slam.orb"), HasSubstr("expected a mapping")));
  EXPECT_THAT(error_of("slam: [1, 2]\n"),
              AllOf(HasSubstr("slam"), HasSubstr("expected a mapping")));
  // In range is SlamConfig::validate's to say, behind the file's name.
  EXPECT_THAT(error_of("slam:\n  loop_closer: {max_correction_per_path: -0.1}\n"),
              AllOf(HasSubstr(".yaml: slam.loop_closer: "), HasSubstr("max_correction_per_path")));
  EXPECT_THAT(error_of("slam:\n  min_tracked: 3\n"),
              AllOf(HasSubstr(".yaml: slam: "), HasSubstr("min_tracked")));
  EXPECT_THAT(error_of("slam:\n  loop_closing: sometimes\n"),
              HasSubstr("mission.yaml: slam.loop_closing: malformed value 'sometimes', expected "
                        "true or false"));
  EXPECT_THAT(error_of("slam:\n  orb: {num_features: 10}\n"),
              HasSubstr("mission.yaml: slam.orb: OrbConfig: num_features 10, expected >= 50"));
  // A typo is told first: it may be why a value is out of range.
  EXPECT_THAT(error_of("slam:\n  min_tracked: 3\n  min_trackd: 30\n"),
              HasSubstr("mission.yaml: slam.min_trackd: unknown key"));
}

}  // namespace
}  // namespace skyobs::mission
