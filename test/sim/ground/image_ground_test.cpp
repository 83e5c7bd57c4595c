// SPDX-License-Identifier: MIT
#include "skyobs/sim/ground/image_ground.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

using skyobs::sim::ground::ImageGround;

cv::Mat checker(int cols, int rows) {
  cv::Mat img(rows, cols, CV_8UC3);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i)
      img.at<cv::Vec3b>(j, i) = cv::Vec3b(i % 256, j % 256, (i / 8 + j / 8) % 2 * 200);
  }
  return img;
}

TEST(ImageGroundTest, ImageLiesCentredWithItsResolution) {
  const cv::Mat img = checker(200, 100);
  ImageGround g(img, 0.5, Eigen::Vector2d(10.0, -20.0));
  EXPECT_DOUBLE_EQ(g.m_per_px(), 0.5);
  // Centre (10, -20) m -> texel col 20 - 100 = -80, row 40 - 50 = -10 for image (0, 0).
  cv::Mat out(100, 200, CV_8UC3);
  g.fill(0, -80, -10, out);
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0);
  // Outside the image: grey.
  cv::Mat off(4, 4, CV_8UC3);
  g.fill(0, 500, 500, off);
  EXPECT_EQ(off.at<cv::Vec3b>(0, 0), cv::Vec3b::all(ImageGround::kOutsideGrey));
  // Straddling the border: image texels where they exist, grey beyond.
  cv::Mat edge(10, 10, CV_8UC3);
  g.fill(0, -85, -10, edge);
  EXPECT_EQ(edge.at<cv::Vec3b>(0, 4), cv::Vec3b::all(ImageGround::kOutsideGrey));
  EXPECT_EQ(edge.at<cv::Vec3b>(0, 5), img.at<cv::Vec3b>(0, 0));
}

TEST(ImageGroundTest, MipLevelsAverageTheImage) {
  const cv::Mat img = checker(256, 256);
  ImageGround g(img, 0.25);  // centred: image texel (0, 0) at (-128, -128), aligned
  cv::Mat l1(128, 128, CV_8UC3);
  g.fill(1, -64, -64, l1);
  cv::Mat mean;
  cv::resize(img, mean, cv::Size(128, 128), 0, 0, cv::INTER_AREA);
  EXPECT_LE(cv::norm(l1, mean, cv::NORM_INF), 1.0);
}

TEST(ImageGroundTest, LoadsAFileAndNamesAMissingOne) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "skyobs_image_ground_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "ortho.png").string();
  const cv::Mat img = checker(64, 64);
  ASSERT_TRUE(cv::imwrite(path, img));
  ImageGround g = ImageGround::load(path, 1.0);
  cv::Mat out(64, 64, CV_8UC3);
  g.fill(0, -32, -32, out);
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0);
  try {
    ImageGround::load((dir / "missing.png").string(), 1.0);
    FAIL() << "missing file accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  EXPECT_THROW(ImageGround(img, -1.0), std::invalid_argument);
  EXPECT_THROW(ImageGround(cv::Mat(), 1.0), std::invalid_argument);
}

}  // namespace
