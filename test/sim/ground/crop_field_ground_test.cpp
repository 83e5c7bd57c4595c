// SPDX-License-Identifier: MIT
#include "skyobs/sim/ground/crop_field_ground.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace {

using skyobs::sim::ground::CropFieldConfig;
using skyobs::sim::ground::CropFieldGround;

cv::Mat region(CropFieldGround& g, int level, long col0, long row0, int cols, int rows) {
  cv::Mat out(rows, cols, CV_8UC3);
  g.fill(level, col0, row0, out);
  return out;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(CropFieldGroundTest, SameSeedSameGroundOtherSeedOtherGround) {
  CropFieldConfig cfg;
  cfg.seed = 42;
  CropFieldGround a(cfg);
  CropFieldGround b(cfg);
  cfg.seed = 43;
  CropFieldGround c(cfg);
  const cv::Mat ra = region(a, 0, -300, 200, 400, 300);
  EXPECT_TRUE(same(ra, region(b, 0, -300, 200, 400, 300)));
  EXPECT_GT(cv::norm(ra, region(c, 0, -300, 200, 400, 300), cv::NORM_L1) / ra.total(), 10.0);
}

TEST(CropFieldGroundTest, TilesAreSeamlessSamplesOfTheLandscape) {
  CropFieldConfig cfg;
  cfg.seed = 7;
  CropFieldGround g(cfg);
  // A region straddling four tiles, texel by texel against the point function.
  const long col0 = cfg.tile_px - 37;
  const long row0 = -41;
  const cv::Mat r = region(g, 0, col0, row0, 90, 80);
  for (int row = 0; row < r.rows; row += 3) {
    for (int col = 0; col < r.cols; col += 3) {
      const double x = (col0 + col + 0.5) * cfg.m_per_px;
      const double y = -(row0 + row + 0.5) * cfg.m_per_px;
      ASSERT_EQ(r.at<cv::Vec3b>(row, col), g.colour_at(x, y)) << "texel " << col << "," << row;
    }
  }
}

TEST(CropFieldGroundTest, MipLevelIsTheBoxMeanOfTheLevelBelow) {
  CropFieldConfig cfg;
  CropFieldGround g(cfg);
  const cv::Mat l0 = region(g, 0, 1000, 2000, 256, 256);
  const cv::Mat l1 = region(g, 1, 500, 1000, 128, 128);
  cv::Mat mean;
  cv::resize(l0, mean, cv::Size(128, 128), 0, 0, cv::INTER_AREA);
  EXPECT_LE(cv::norm(l1, mean, cv::NORM_INF), 1.0);
  const cv::Mat l3 = region(g, 3, 125, 250, 32, 32);
  cv::resize(l0, mean, cv::Size(32, 32), 0, 0, cv::INTER_AREA);
  EXPECT_LE(cv::norm(l3, mean, cv::NORM_INF), 2.0);
}

TEST(CropFieldGroundTest, MemoryStaysBoundedOverATwoKilometreFlight) {
  CropFieldConfig cfg;
  cfg.tile_px = 128;  // 32 m tiles: many tiles, little ground to generate
  cfg.max_cached_tiles = 12;
  CropFieldGround g(cfg);
  const cv::Mat first = region(g, 2, 0, 0, 60, 40);
  // 2 km east at level 2 (1 m texels): 60 tile columns along track.
  for (long col = 0; col < 2000; col += 20) {
    region(g, 2, col, 0, 60, 40);
    EXPECT_LE(g.cached_tiles(), cfg.max_cached_tiles);
  }
  EXPECT_GT(g.generated_tiles(), 100);
  // Evicted tiles come back bit for bit.
  EXPECT_TRUE(same(first, region(g, 2, 0, 0, 60, 40)));
}

TEST(CropFieldGroundTest, LooksLikeCropFieldsWithRoadsAndHedges) {
  CropFieldConfig cfg;
  cfg.seed = 3;
  CropFieldGround g(cfg);
  // 2 km x 2 km at 4 m: count asphalt grey, dark hedge/tree green and distinct parcel tints.
  int grey = 0, dark_green = 0, n = 0;
  cv::Mat small(512, 512, CV_8UC3);
  for (int j = 0; j < 512; ++j) {
    for (int i = 0; i < 512; ++i) {
      const cv::Vec3b c = g.colour_at(4.0 * i + 0.3, -4.0 * j - 0.3);
      small.at<cv::Vec3b>(j, i) = c;
      ++n;
      const int b = c[0], gr = c[1], r = c[2];
      if (std::abs(b - gr) < 10 && std::abs(gr - r) < 10 && gr > 75 && gr < 140) ++grey;
      if (gr < 120 && gr > b + 25 && gr > r + 15) ++dark_green;
    }
  }
  EXPECT_GT(grey, n / 200) << "roads";
  EXPECT_LT(grey, n / 10);
  EXPECT_GT(dark_green, n / 200) << "hedges and trees";
  // Parcels differ: the 16 x 16 grid of 128 m means spans a wide range of colours.
  cv::Mat means;
  cv::resize(small, means, cv::Size(16, 16), 0, 0, cv::INTER_AREA);
  cv::Scalar mu, sigma;
  cv::meanStdDev(means.reshape(1, 16 * 16 * 3 / 3), mu, sigma);
  EXPECT_GT(sigma[0], 12.0);
}

TEST(CropFieldGroundTest, RejectsBadConfigAndLevels) {
  CropFieldConfig cfg;
  cfg.tile_px = 100;
  EXPECT_THROW(CropFieldGround{cfg}, std::invalid_argument);
  cfg = CropFieldConfig{};
  cfg.m_per_px = 0.0;
  EXPECT_THROW(CropFieldGround{cfg}, std::invalid_argument);
  cfg = CropFieldConfig{};
  CropFieldGround g(cfg);
  cv::Mat out(10, 10, CV_8UC3);
  EXPECT_THROW(g.fill(g.max_level() + 1, 0, 0, out), std::invalid_argument);
  cv::Mat grey(10, 10, CV_8UC1);
  EXPECT_THROW(g.fill(0, 0, 0, grey), std::invalid_argument);
}

}  // namespace
