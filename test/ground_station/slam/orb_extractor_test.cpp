// SPDX-License-Identifier: MIT
#include "skyobs/slam/orb_extractor.hpp"

#include <cstdio>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rendered_sequence.hpp"

namespace skyobs::slam {
namespace {

cv::Mat rendered_image() {
  test_data::Renderer renderer;
  return renderer.render(test_data::fly(30.0, 0.0, 3).front());
}

TEST(SlamOrbExtractorTest, SpreadsFeaturesOverTheCropImage) {
  const cv::Mat image = rendered_image();
  OrbExtractor orb;
  const Frame f = orb.extract(0, 0, image);
  const OrbConfig& c = orb.config();
  EXPECT_GE(static_cast<int>(f.size()), 1000);
  EXPECT_LE(static_cast<int>(f.size()), c.num_features);
  EXPECT_EQ(f.descriptors.rows, static_cast<int>(f.size()));
  EXPECT_EQ(f.descriptors.cols, 32);
  // Grid distribution: nearly every cell has features, none hoards them.
  std::vector<int> cells(static_cast<std::size_t>(c.grid_cols * c.grid_rows), 0);
  for (const cv::KeyPoint& kp : f.keypoints) {
    const int col = static_cast<int>(kp.pt.x * c.grid_cols / image.cols);
    const int row = static_cast<int>(kp.pt.y * c.grid_rows / image.rows);
    ++cells[static_cast<std::size_t>(row * c.grid_cols + col)];
  }
  int empty = 0, most = 0;
  for (const int n : cells) {
    empty += n == 0 ? 1 : 0;
    most = std::max(most, n);
  }
  EXPECT_LE(empty, 4);
  EXPECT_LT(most, static_cast<int>(f.size()) / 8);  // uniform would be 1/48
  // Several pyramid levels are used.
  int max_level = 0;
  for (const cv::KeyPoint& kp : f.keypoints) max_level = std::max(max_level, kp.octave);
  EXPECT_GE(max_level, 3);
}

TEST(SlamOrbExtractorTest, SameImageSameFeatures) {
  const cv::Mat image = rendered_image();
  OrbExtractor a, b;
  const Frame fa = a.extract(0, 0, image), fb = b.extract(0, 0, image);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa.keypoints[i].pt, fb.keypoints[i].pt);
    EXPECT_EQ(fa.keypoints[i].octave, fb.keypoints[i].octave);
  }
  EXPECT_EQ(cv::norm(fa.descriptors, fb.descriptors, cv::NORM_HAMMING), 0.0);
}

TEST(SlamOrbExtractorTest, BlankImageHasNoFeatures) {
  OrbExtractor orb;
  const Frame f = orb.extract(0, 0, cv::Mat(600, 800, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(f.size(), 0u);
  EXPECT_TRUE(f.features_in_area(400, 300, 100).empty());
}

TEST(SlamOrbExtractorTest, FeaturesInAreaFindsExactlyTheKeypointsInTheDisc) {
  const cv::Mat image = rendered_image();
  OrbExtractor orb;
  const Frame f = orb.extract(0, 0, image);
  const double u = 333.0, v = 222.0, r = 57.0;
  std::vector<int> brute;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if ((f.pixel(i) - Eigen::Vector2d(u, v)).norm() <= r) brute.push_back(static_cast<int>(i));
  }
  EXPECT_EQ(f.features_in_area(u, v, r), brute);
  EXPECT_FALSE(brute.empty());
}

// The two FAST thresholds: on a low-contrast copy of the image (a third of the contrast) the
// first threshold finds too few corners and the second is used; a single threshold at the
// first finds fewer features.
TEST(SlamOrbExtractorTest, FallsBackToTheLowerFastThresholdOnLowContrast) {
  const cv::Mat image = rendered_image();
  cv::Mat faint;
  image.convertTo(faint, CV_8UC1, 1.0 / 3.0, 85.0);
  OrbExtractor two;
  OrbConfig c;
  c.min_fast_threshold = c.fast_threshold;
  OrbExtractor one(c);
  c.fast_threshold = c.min_fast_threshold = OrbConfig{}.min_fast_threshold;
  OrbExtractor low(c);
  const Frame f_two = two.extract(0, 0, faint), f_one = one.extract(0, 0, faint),
              f_low = low.extract(0, 0, faint);
  std::printf(
      "low contrast: %zu features with the fallback, %zu without, %zu at the low threshold alone\n",
      f_two.size(), f_one.size(), f_low.size());
  EXPECT_LT(f_one.size(), f_two.size());
  ASSERT_EQ(f_two.size(), f_low.size());
  for (std::size_t i = 0; i < f_two.size(); ++i)
    EXPECT_EQ(f_two.keypoints[i].pt, f_low.keypoints[i].pt);
  // On the full-contrast image the first threshold suffices: the features are its own.
  const Frame g_two = two.extract(0, 0, image), g_one = one.extract(0, 0, image);
  ASSERT_EQ(g_two.size(), g_one.size());
  for (std::size_t i = 0; i < g_two.size(); ++i)
    EXPECT_EQ(g_two.keypoints[i].pt, g_one.keypoints[i].pt);
}

TEST(SlamOrbExtractorTest, RejectsBadConfig) {
  OrbConfig c;
  c.min_fast_threshold = c.fast_threshold + 1;
  EXPECT_THROW(OrbExtractor{c}, std::invalid_argument);
  c = OrbConfig{};
  c.num_features = 10;
  EXPECT_THROW(OrbExtractor{c}, std::invalid_argument);
  c = OrbConfig{};
  c.scale_factor = 1.0f;
  EXPECT_THROW(OrbExtractor{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
