// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/scene_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/sim/ground/image_ground.hpp"

namespace {

namespace fs = std::filesystem;
using skyobs::sim::camera::load_scene_config;
using skyobs::sim::camera::make_ground;

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / "skyobs_scene_config_test";
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

TEST(SceneConfigTest, ReadsCameraAndProceduralGround) {
  const fs::path f = scratch() / "crop.yaml";
  write(f,
        "camera: {width: 640, height: 480, hfov_deg: 50, colour: true}\nground: {seed: 99, "
        "m_per_px: 0.5}\n");
  const auto c = load_scene_config(f.string());
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_EQ(c.camera.height, 480);
  EXPECT_NEAR(c.camera.hfov, 50.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_TRUE(c.camera.colour);
  EXPECT_EQ(c.crop_fields.seed, 99u);
  EXPECT_TRUE(c.image_path.empty());
  EXPECT_DOUBLE_EQ(make_ground(c)->m_per_px(), 0.5);
}

TEST(SceneConfigTest, ReadsAnOrthophotoRelativeToTheFile) {
  const fs::path dir = scratch();
  ASSERT_TRUE(
      cv::imwrite((dir / "ortho.png").string(), cv::Mat(64, 64, CV_8UC3, cv::Scalar(10, 20, 30))));
  write(dir / "ortho.yaml", "ground: {image: ortho.png, m_per_px: 2.0, centre: [100, -50]}\n");
  const auto c = load_scene_config((dir / "ortho.yaml").string());
  EXPECT_EQ(fs::path(c.image_path), dir / "ortho.png");
  EXPECT_EQ(c.image_centre, Eigen::Vector2d(100, -50));
  auto g = make_ground(c);
  EXPECT_DOUBLE_EQ(g->m_per_px(), 2.0);
  cv::Mat out(1, 1, CV_8UC3);
  g->fill(0, 50, 25, out);  // texel of world (101, -51): inside the image
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
}

// The message reading a mission file "m.yaml" holding `text` fails with.
std::string error_of(const std::string& text) {
  try {
    skyobs::config::read_text(text, "m.yaml", [](skyobs::config::Section& top) {
      return skyobs::sim::camera::read_scene_config(top);
    });
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

// Each section: an unknown, a malformed, an out-of-range and (an image's m_per_px) a missing
// key, named with the file and the section.
TEST(SceneConfigTest, NamesTheFileSectionAndKeyOfBadValues) {
  // camera
  EXPECT_EQ(error_of("camera: {width: many}\n"),
            "m.yaml: camera.width: malformed value 'many', expected an integer");
  EXPECT_EQ(error_of("camera: {colour: grey}\n"),
            "m.yaml: camera.colour: malformed value 'grey', expected true or false");
  EXPECT_EQ(error_of("camera: {hfov_deg: 0}\n"),
            "m.yaml: camera.hfov_deg: 0, expected in (0, 170)");
  EXPECT_EQ(error_of("camera: {height: 4}\n"), "m.yaml: camera.height: 4, expected >= 8");
  EXPECT_EQ(error_of("camera: {rate_hz: -32}\n"), "m.yaml: camera.rate_hz: -32, expected > 0");
  EXPECT_EQ(error_of("camera: {rate: 32}\n"),
            "m.yaml: camera.rate: unknown key (known: colour, height, hfov_deg, rate_hz, width)");
  // procedural ground
  EXPECT_EQ(error_of("ground: {seed: -1}\n"),
            "m.yaml: ground.seed: malformed value '-1', expected an integer >= 0");
  EXPECT_EQ(error_of("ground: {tile_px: 32}\n"), "m.yaml: ground.tile_px: 32, expected >= 64");
  EXPECT_EQ(error_of("ground: {hedge_fraction: 1.5}\n"),
            "m.yaml: ground.hedge_fraction: 1.5, expected in [0, 1]");
  EXPECT_THAT(error_of("ground: {tile_px: 100}\n"),
              ::testing::HasSubstr("m.yaml: ground: CropFieldConfig: tile_px 100 must be a power "
                                   "of two"));
  EXPECT_THAT(error_of("ground: {sed: 3}\n"),
              ::testing::HasSubstr("m.yaml: ground.sed: unknown key (known: block_size, "));
  EXPECT_EQ(error_of("ground: {centre: [0, 0]}\n"),
            "m.yaml: ground.centre: the centre of an 'image', which is not given");
  // orthophoto
  EXPECT_EQ(error_of("ground: {image: x.png}\n"),
            "m.yaml: ground.m_per_px: missing key (the image's ground resolution)");
  EXPECT_EQ(error_of("ground: {image: x.png, m_per_px: 0}\n"),
            "m.yaml: ground.m_per_px: 0, expected > 0");
  EXPECT_EQ(error_of("ground: {image: x.png, m_per_px: 1, centre: [1, 2, 3]}\n"),
            "m.yaml: ground.centre: malformed value '[1, 2, 3]', expected [x, y] (2 numbers)");
  EXPECT_EQ(error_of("ground: {image: x.png, m_per_px: 1, seed: 3}\n"),
            "m.yaml: ground.seed: a key of the procedural ground, not used with 'image'");
  EXPECT_EQ(error_of("ground: 3\n"), "m.yaml: ground: expected a mapping, got '3'");
}

TEST(SceneConfigTest, ASceneFileHoldsTheCameraAndTheGroundAlone) {
  const fs::path dir = scratch();
  write(dir / "scene.yaml", "camera: {width: 640}\nground: {seed: 2}\n");
  EXPECT_EQ(load_scene_config((dir / "scene.yaml").string()).camera.width, 640);
  write(dir / "bad.yaml", "camera: {width: 640}\nmission: crop\n");
  try {
    load_scene_config((dir / "bad.yaml").string());
    FAIL() << "accepted mission:";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bad.yaml: mission: unknown key (known: camera, "
                                               "ground)"));
  }
  EXPECT_THROW(load_scene_config((dir / "missing.yaml").string()), std::invalid_argument);
}

}  // namespace
