// SPDX-License-Identifier: MIT
#include "skyobs/slam/pinhole_camera.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

#include "rendered_sequence.hpp"

namespace skyobs::slam {
namespace {

constexpr double kTight = 1e-12;  // [-] relative, arithmetic only

TEST(SlamPinholeCameraTest, FromHfovMatchesTheSimulatedCamera) {
  test_data::Renderer renderer;
  const PinholeCamera cam = renderer.pinhole();
  const Eigen::Matrix3d K_sim = renderer.camera().intrinsics();
  EXPECT_TRUE(cam.K().isApprox(K_sim, kTight)) << cam.K() << "\nvs\n" << K_sim;
  EXPECT_EQ(cam.width, 800);
  EXPECT_EQ(cam.height, 600);
}

TEST(SlamPinholeCameraTest, ProjectInvertsUnproject) {
  const PinholeCamera cam = PinholeCamera::from_hfov(800, 600, 61.0 * M_PI / 180.0);
  const Eigen::Vector2d uv(123.25, 456.5);
  const Eigen::Vector3d ray = cam.unproject(uv);
  EXPECT_DOUBLE_EQ(ray.z(), 1.0);
  EXPECT_TRUE(cam.project(150.0 * ray).isApprox(uv, kTight));
  EXPECT_TRUE(cam.in_image(uv));
  EXPECT_FALSE(cam.in_image(Eigen::Vector2d(-0.5, 10.0)));
  EXPECT_FALSE(cam.in_image(Eigen::Vector2d(10.0, 599.5)));
}

TEST(SlamPinholeCameraTest, RejectsBadValues) {
  EXPECT_THROW(PinholeCamera::from_hfov(800, 600, 0.0), std::invalid_argument);
  EXPECT_THROW(PinholeCamera::from_hfov(8, 600, 1.0), std::invalid_argument);
  PinholeCamera c;
  c.fx = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
