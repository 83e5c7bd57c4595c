// SPDX-License-Identifier: MIT
#include "skyobs/error_model/edge_features.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>
#include "skyobs/math/constants.hpp"

namespace skyobs::error_model {
namespace {

constexpr double kTight = 1e-9;
using skyobs::math::kPi;

CameraIntrinsics test_camera() {
  CameraIntrinsics c;
  c.width = 800;
  c.height = 600;
  c.fx = c.fy = 400.0;  // footprint 2 * (400/400) h = 2h wide, 1.5h tall
  c.cx = 400.0;
  c.cy = 300.0;
  return c;
}

// Nadir camera at (x, y, h): optical z down, image x along +x (east), image y along -y.
Eigen::Isometry3d nadir(double x, double y, double h) {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R_WC;
  R_WC << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  X_WC.linear() = R_WC;
  X_WC.translation() = Eigen::Vector3d(x, y, h);
  return X_WC;
}

// An edge's raw data without landmarks: two nadir cameras at 150 m, 20 m apart along x.
EdgeRawData two_nadir_cameras() {
  EdgeRawData raw;
  raw.intrinsics = test_camera();
  raw.X_WCi = nadir(0.0, 0.0, 150.0);
  raw.X_WCj = nadir(20.0, 0.0, 150.0);
  return raw;
}

TEST(EdgeFeaturesTest, BinIndexIsHalfOpenWithUnboundedLastBin) {
  EXPECT_EQ(bin_index(EdgeFeatures::kParallaxEdgesDeg, 0.0), 0);
  EXPECT_EQ(bin_index(EdgeFeatures::kParallaxEdgesDeg, 0.4999), 0);
  EXPECT_EQ(bin_index(EdgeFeatures::kParallaxEdgesDeg, 0.5), 1);
  EXPECT_EQ(bin_index(EdgeFeatures::kParallaxEdgesDeg, 16.0), 6);
  EXPECT_EQ(bin_index(EdgeFeatures::kParallaxEdgesDeg, 170.0), 6);
  EXPECT_THROW(bin_index(EdgeFeatures::kParallaxEdgesDeg, -0.1), std::invalid_argument);
  EXPECT_THROW(bin_index(EdgeFeatures::kParallaxEdgesDeg, NAN), std::invalid_argument);
}

TEST(EdgeFeaturesTest, NadirFootprintIsTheExpectedRectangle) {
  const auto fp = ground_footprint(nadir(10.0, 20.0, 100.0), test_camera());
  ASSERT_EQ(fp.size(), 4u);
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const auto& p : fp) {
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  EXPECT_NEAR(min_x, 10.0 - 100.0, kTight);
  EXPECT_NEAR(max_x, 10.0 + 100.0, kTight);
  EXPECT_NEAR(min_y, 20.0 - 75.0, kTight);
  EXPECT_NEAR(max_y, 20.0 + 75.0, kTight);
  EXPECT_NEAR(convex_intersection_area(fp, fp), 200.0 * 150.0, 1e-6);
}

TEST(EdgeFeaturesTest, OverlapOfShiftedAndRotatedFootprints) {
  const CameraIntrinsics cam = test_camera();
  const auto a = ground_footprint(nadir(0.0, 0.0, 100.0), cam);
  const auto b = ground_footprint(nadir(50.0, 30.0, 100.0), cam);
  EXPECT_NEAR(convex_intersection_area(a, b), (200.0 - 50.0) * (150.0 - 30.0), 1e-6);
  const auto far = ground_footprint(nadir(500.0, 0.0, 100.0), cam);
  EXPECT_NEAR(convex_intersection_area(a, far), 0.0, kTight);
  // A square rotated by 45 degrees about its centre over itself: the octagon of area
  // 2 (sqrt 2 - 1) s^2 for side s... here with a 200 x 200 square footprint.
  CameraIntrinsics square = cam;
  square.height = 800;
  square.cy = 400.0;
  Eigen::Isometry3d rotated = nadir(0.0, 0.0, 100.0);
  rotated.linear() =
      Eigen::AngleAxisd(kPi / 4.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * rotated.linear();
  const double s = 200.0;
  EXPECT_NEAR(convex_intersection_area(ground_footprint(nadir(0.0, 0.0, 100.0), square),
                                       ground_footprint(rotated, square)),
              2.0 * (std::sqrt(2.0) - 1.0) * s * s, 1e-6);
}

TEST(EdgeFeaturesTest, FootprintAboveTheHorizonIsAnError) {
  Eigen::Isometry3d level = nadir(0.0, 0.0, 100.0);
  level.linear() = Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                   level.linear();  // optical axis horizontal
  EXPECT_THROW(ground_footprint(level, test_camera()), std::invalid_argument);
  EXPECT_THROW(ground_footprint(nadir(0.0, 0.0, -1.0), test_camera()), std::invalid_argument);
}

TEST(EdgeFeaturesTest, HistogramsOfKnownLandmarks) {
  EdgeRawData raw = two_nadir_cameras();
  // Landmark below the midpoint: parallax 2 atan(10/150) = 7.63 deg (bin [4, 8)),
  // distance sqrt(150^2 + 10^2) = 150.3 m (bin [150, 200)).
  CovisibleLandmark a;
  a.p_WL = Eigen::Vector3d(10.0, 0.0, 0.0);
  a.num_observations = 2;  // 0 others: bin 0
  a.saliency = 2.5;        // bin [2, 3)
  CovisibleLandmark b = a;
  b.p_WL = Eigen::Vector3d(10.0, 0.0, 120.0);  // 30 m below: parallax 36.9 deg, dist 31.6 m
  b.num_observations = 6;                      // 4 others: bin [3, 5)
  b.saliency = 7.0;                            // last bin
  raw.landmarks = {a, b};
  const EdgeFeatures f = compute_edge_features(raw);
  EXPECT_EQ(f.num_covisible, 2);
  EXPECT_DOUBLE_EQ(f.parallax[4], 0.5);
  EXPECT_DOUBLE_EQ(f.parallax[6], 0.5);
  EXPECT_DOUBLE_EQ(f.distance[3], 0.5);
  EXPECT_DOUBLE_EQ(f.distance[0], 0.5);
  EXPECT_DOUBLE_EQ(f.other_observations[0], 0.5);
  EXPECT_DOUBLE_EQ(f.other_observations[3], 0.5);
  EXPECT_DOUBLE_EQ(f.saliency[2], 0.5);
  EXPECT_DOUBLE_EQ(f.saliency[6], 0.5);
  // Footprints 300 x 225 m, shifted by 20 m.
  EXPECT_NEAR(f.overlap_area, 280.0 * 225.0, 1e-6);
  const Eigen::VectorXd x = f.to_vector();
  ASSERT_EQ(x.size(), EdgeFeatures::kSize);
  EXPECT_NEAR(x(0), std::log(3.0), kTight);
  EXPECT_NEAR(x(EdgeFeatures::kThesisSize - 1), 280.0 * 225.0 / EdgeFeatures::kAreaScale, kTight);
  EXPECT_NEAR(x.segment(1, 4 * EdgeFeatures::kBins).sum(), 4.0, kTight);
  // Two nadir cameras with the same attitude: no rotation, no tilt.
  EXPECT_NEAR(x(EdgeFeatures::kSize - 2), 0.0, kTight);
  EXPECT_NEAR(x(EdgeFeatures::kSize - 1), 0.0, kTight);
}

TEST(EdgeFeaturesTest, RelativeRotationAndTiltOfBankedAndTurnedCameras) {
  EdgeRawData raw = two_nadir_cameras();
  // Camera j yawed by 30 degrees about the vertical: a rotation of 30, no tilt.
  raw.X_WCj.linear() =
      Eigen::AngleAxisd(30.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      raw.X_WCj.linear();
  EdgeFeatures f = compute_edge_features(raw);
  EXPECT_NEAR(f.relative_rotation_deg, 30.0, 1e-9);
  EXPECT_NEAR(f.tilt_deg, 0.0, 1e-9);
  // Then banked by 20 degrees about the flight direction (W's x): its axis is 20 degrees off
  // the nadir, the mean tilt 10; the rotation between the two is the composition's angle.
  const Eigen::Matrix3d bank =
      Eigen::AngleAxisd(20.0 * kPi / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  raw.X_WCj.linear() = bank * raw.X_WCj.linear();
  f = compute_edge_features(raw);
  EXPECT_NEAR(f.tilt_deg, 10.0, 1e-9);
  const double expected =
      Eigen::AngleAxisd(raw.X_WCi.linear().transpose() * raw.X_WCj.linear()).angle() * 180.0 / kPi;
  EXPECT_NEAR(f.relative_rotation_deg, expected, 1e-9);
  EXPECT_GT(f.relative_rotation_deg, 30.0);
  EXPECT_LT(f.relative_rotation_deg, 50.0);
  // A camera facing the opposite way along the legs: 180 degrees. Symmetric in i and j.
  raw.X_WCj = nadir(20.0, 0.0, 150.0);
  raw.X_WCj.linear() =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * raw.X_WCj.linear();
  f = compute_edge_features(raw);
  EXPECT_NEAR(f.relative_rotation_deg, 180.0, 1e-6);
  std::swap(raw.X_WCi, raw.X_WCj);
  EXPECT_NEAR(compute_edge_features(raw).relative_rotation_deg, 180.0, 1e-6);
  const Eigen::VectorXd x = f.to_vector();
  EXPECT_NEAR(x(EdgeFeatures::kSize - 2), 1.0, 1e-8);
  EXPECT_NEAR(x(EdgeFeatures::kSize - 1), 0.0, kTight);
}

TEST(EdgeFeaturesTest, BadLandmarksAreErrors) {
  EdgeRawData raw = two_nadir_cameras();
  CovisibleLandmark lm;
  lm.num_observations = 1;
  raw.landmarks = {lm};
  EXPECT_THROW(compute_edge_features(raw), std::invalid_argument);
  raw.landmarks[0].num_observations = 2;
  raw.landmarks[0].saliency = -1.0;
  EXPECT_THROW(compute_edge_features(raw), std::invalid_argument);
  raw.landmarks.clear();
  raw.intrinsics.fx = 0.0;
  EXPECT_THROW(compute_edge_features(raw), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::error_model
