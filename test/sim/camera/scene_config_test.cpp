// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/scene_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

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

TEST(SceneConfigTest, NamesTheFileAndKeyOfBadValues) {
  const fs::path dir = scratch();
  write(dir / "bad.yaml", "camera: {width: many}\n");
  try {
    load_scene_config((dir / "bad.yaml").string());
    FAIL() << "accepted width: many";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
  write(dir / "nores.yaml", "ground: {image: x.png}\n");
  EXPECT_THROW(load_scene_config((dir / "nores.yaml").string()), std::runtime_error);
  write(dir / "hfov.yaml", "camera: {hfov_deg: 0}\n");
  EXPECT_THROW(load_scene_config((dir / "hfov.yaml").string()), std::runtime_error);
  EXPECT_THROW(load_scene_config((dir / "missing.yaml").string()), std::runtime_error);
}

}  // namespace
