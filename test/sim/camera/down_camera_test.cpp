// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/down_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "skyobs/math/constants.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/sim/ground/image_ground.hpp"

namespace {

using skyobs::sim::camera::camera_pose;
using skyobs::sim::camera::CameraConfig;
using skyobs::sim::camera::DownCamera;
using skyobs::sim::ground::CropFieldConfig;
using skyobs::sim::ground::CropFieldGround;
using skyobs::sim::ground::ImageGround;

using skyobs::math::kDeg;
constexpr double kSubPixel = 0.15;  // [px] tolerance of a projected mark's centroid

// A black orthophoto (0.25 m/px, centred on the origin) with Gaussian marks at known points.
ImageGround marked_ground(const std::vector<Eigen::Vector2d>& marks) {
  constexpr int kSide = 1600;     // [px] 400 m
  constexpr double kM = 0.25;     // [m/px]
  constexpr double kSigma = 1.2;  // [m]
  cv::Mat img(kSide, kSide, CV_8UC3, cv::Scalar::all(0));
  for (int j = 0; j < kSide; ++j) {
    for (int i = 0; i < kSide; ++i) {
      const double x = (i + 0.5 - 0.5 * kSide) * kM;
      const double y = -(j + 0.5 - 0.5 * kSide) * kM;
      double v = 0.0;
      for (const Eigen::Vector2d& p : marks) {
        const double d2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
        if (d2 < 100.0) v += 250.0 * std::exp(-0.5 * d2 / (kSigma * kSigma));
      }
      img.at<cv::Vec3b>(j, i) = cv::Vec3b::all(cv::saturate_cast<unsigned char>(v));
    }
  }
  return ImageGround(img, kM);
}

// Intensity-weighted centroid of the image in a window around a guess.
Eigen::Vector2d centroid(const cv::Mat& grey, const Eigen::Vector2d& guess, int half) {
  double s = 0.0, su = 0.0, sv = 0.0;
  const int u0 = static_cast<int>(std::lround(guess.x()));
  const int v0 = static_cast<int>(std::lround(guess.y()));
  for (int v = v0 - half; v <= v0 + half; ++v) {
    for (int u = u0 - half; u <= u0 + half; ++u) {
      const double w = grey.at<unsigned char>(v, u);
      s += w;
      su += w * u;
      sv += w * v;
    }
  }
  return {su / s, sv / s};
}

TEST(DownCameraTest, FocalLengthOfTheThesisCamera) {
  const CameraConfig cfg;
  EXPECT_NEAR(cfg.focal_px(), 400.0 / std::tan(30.5 * kDeg), 1e-9);
  EXPECT_NEAR(cfg.focal_px(), 679.1, 0.05);
}

TEST(DownCameraTest, LevelCameraSeesTheTrackUpAndTheLeftSideLeft) {
  CropFieldGround ground(CropFieldConfig{});
  DownCamera cam(CameraConfig{}, ground);
  const Eigen::Isometry3d X_WC = camera_pose({0, 0, 150}, 0, 0, 0);  // heading east
  Eigen::Vector2d ahead, left, below;
  ASSERT_TRUE(cam.project(X_WC, {10, 0, 0}, &ahead));
  ASSERT_TRUE(cam.project(X_WC, {0, 10, 0}, &left));
  ASSERT_TRUE(cam.project(X_WC, {0, 0, 0}, &below));
  EXPECT_NEAR(below.x(), 399.5, 1e-9);
  EXPECT_NEAR(below.y(), 299.5, 1e-9);
  EXPECT_LT(ahead.y(), below.y() - 40.0);
  EXPECT_NEAR(ahead.x(), below.x(), 1e-9);
  EXPECT_LT(left.x(), below.x() - 40.0);
  // 10 m at 150 m is f * 10 / 150 px.
  EXPECT_NEAR(below.y() - ahead.y(), cam.config().focal_px() * 10.0 / 150.0, 1e-9);
}

TEST(DownCameraTest, GroundMarksAppearAtTheirPinholePixels) {
  std::vector<Eigen::Vector2d> marks;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -2; j <= 2; ++j) marks.emplace_back(22.0 * i + 1.3, 19.0 * j - 0.7);
  }
  ImageGround ground = marked_ground(marks);
  DownCamera cam(CameraConfig{}, ground);
  const Eigen::Isometry3d poses[] = {
      camera_pose({0.37, -0.61, 150.0}, 0.0, 0.0, 0.0),
      camera_pose({3.1, 2.2, 150.0}, 3.0 * kDeg, -4.0 * kDeg, 37.0 * kDeg),
      camera_pose({-5.3, 1.9, 120.0}, -2.0 * kDeg, 2.5 * kDeg, -121.0 * kDeg),
  };
  for (const Eigen::Isometry3d& X_WC : poses) {
    const auto shot = cam.render(0, X_WC);
    EXPECT_EQ(shot.mip_level, 0);
    const Eigen::Matrix3d H = cam.ground_to_image(X_WC);
    int checked = 0;
    for (const Eigen::Vector2d& p : marks) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.project(X_WC, {p.x(), p.y(), 0.0}, &px));
      EXPECT_LT(
          (H * p.homogeneous()).hnormalized().cast<double>().eval().isApprox(px, 1e-9) ? 0.0 : 1.0,
          0.5);
      if (px.x() < 25 || px.y() < 25 || px.x() > 775 || px.y() > 575) continue;
      const Eigen::Vector2d c = centroid(shot.image, px, 20);
      EXPECT_LT((c - px).norm(), kSubPixel) << "mark " << p.transpose() << " at " << px.transpose();
      ++checked;
    }
    EXPECT_GE(checked, 15);
  }
}

TEST(DownCameraTest, TwoFramesTwentyMetresApartMatchWithTheTrueHomography) {
  CropFieldConfig gcfg;
  gcfg.seed = 11;
  CropFieldGround ground(gcfg);
  DownCamera cam(CameraConfig{}, ground);
  const double yaw = 0.3;
  const Eigen::Vector3d p1(210.0, -95.0, 150.0);
  const Eigen::Vector3d p2 = p1 + 20.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Isometry3d X1 = camera_pose(p1, 1.0 * kDeg, -0.5 * kDeg, yaw);
  const Eigen::Isometry3d X2 = camera_pose(p2, -0.8 * kDeg, 1.2 * kDeg, yaw + 0.02);
  const cv::Mat a = cam.render(0, X1).image;
  const cv::Mat b = cam.render(625000, X2).image;

  cv::Ptr<cv::ORB> orb = cv::ORB::create(3000);
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  orb->detectAndCompute(a, cv::noArray(), ka, da);
  orb->detectAndCompute(b, cv::noArray(), kb, db);
  cv::BFMatcher matcher(cv::NORM_HAMMING, true);
  std::vector<cv::DMatch> matches;
  matcher.match(da, db, matches);
  std::vector<cv::Point2f> pa, pb;
  for (const cv::DMatch& m : matches) {
    pa.push_back(ka[m.queryIdx].pt);
    pb.push_back(kb[m.trainIdx].pt);
  }
  ASSERT_GE(pa.size(), 500u);
  std::vector<unsigned char> inlier;
  const cv::Mat H = cv::findHomography(pa, pb, cv::RANSAC, 2.0, inlier);
  ASSERT_FALSE(H.empty());
  int inliers = 0;
  for (const unsigned char f : inlier) inliers += f;
  EXPECT_GE(inliers, 500) << matches.size() << " matches";
  // The plane's true image-to-image homography: H_21 = H_g2 H_g1^-1.
  const Eigen::Matrix3d T = cam.ground_to_image(X2) * cam.ground_to_image(X1).inverse();
  double worst = 0.0;
  for (double u = 100; u <= 700; u += 100) {
    for (double v = 150; v <= 450; v += 100) {  // points of image 1 that image 2 also sees
      const Eigen::Vector2d truth = (T * Eigen::Vector3d(u, v, 1)).hnormalized();
      cv::Matx31d q = cv::Matx33d(H) * cv::Matx31d(u, v, 1);
      worst = std::max(worst, (Eigen::Vector2d(q(0) / q(2), q(1) / q(2)) - truth).norm());
    }
  }
  EXPECT_LT(worst, 1.0) << "px, estimated against true homography";
}

TEST(DownCameraTest, HighViewsSampleACoarserLevelWithoutAliasing) {
  // One-texel checkerboard: point sampling at 4 texels per pixel would alias into stripes;
  // the mip level averages it to uniform grey.
  cv::Mat img(4096, 4096, CV_8UC3);
  for (int j = 0; j < img.rows; ++j) {
    for (int i = 0; i < img.cols; ++i)
      img.at<cv::Vec3b>(j, i) = cv::Vec3b::all((i + j) % 2 ? 255 : 0);
  }
  ImageGround ground(img, 0.25);  // 1 km square
  DownCamera cam(CameraConfig{}, ground);
  const auto shot = cam.render(0, camera_pose({0, 0, 600}, 0, 0, 0.4));  // 0.88 m pixels
  EXPECT_EQ(shot.mip_level, 2);
  cv::Scalar mu, sigma;
  cv::meanStdDev(shot.image, mu, sigma);
  EXPECT_NEAR(mu[0], 127.5, 2.0);
  EXPECT_LT(sigma[0], 3.0);
}

TEST(DownCameraTest, SamePoseSameImageAndColourOption) {
  CropFieldGround ground(CropFieldConfig{});
  DownCamera grey(CameraConfig{}, ground);
  CameraConfig ccfg;
  ccfg.colour = true;
  DownCamera colour(ccfg, ground);
  const Eigen::Isometry3d X = camera_pose({50, 60, 150}, 0.01, 0.02, 1.0);
  const auto a = grey.render(1, X);
  const auto b = grey.render(2, X);
  EXPECT_EQ(a.image.type(), CV_8UC1);
  EXPECT_EQ(a.image.size(), cv::Size(800, 600));
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(b.utime, 2);
  EXPECT_TRUE(b.X_WC.isApprox(X));
  EXPECT_EQ(colour.render(3, X).image.type(), CV_8UC3);
}

TEST(DownCameraTest, RejectsViewsThatMissTheGround) {
  CropFieldGround ground(CropFieldConfig{});
  DownCamera cam(CameraConfig{}, ground);
  EXPECT_THROW(cam.render(0, camera_pose({0, 0, -1}, 0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(cam.render(0, camera_pose({0, 0, 150}, 0, 80 * kDeg, 0)), std::invalid_argument);
  CameraConfig bad;
  bad.hfov = 0.0;
  EXPECT_THROW(DownCamera(bad, ground), std::invalid_argument);
}

}  // namespace
