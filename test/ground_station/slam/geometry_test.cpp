// SPDX-License-Identifier: MIT
#include "skyobs/slam/geometry.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

constexpr double kExact = 1e-9;  // [m] noise-free triangulation

TEST(SlamGeometryTest, TriangulatesANoiseFreePoint) {
  const Eigen::Isometry3d X_C2C1 = make_isometry(
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix(),
      Eigen::Vector3d(-10.0, 0.5, 0.3));
  const Eigen::Vector3d p_C1(12.0, -7.0, 150.0);
  const Eigen::Vector3d p_C2 = X_C2C1 * p_C1;
  const auto p = triangulate(p_C1 / p_C1.z(), p_C2 / p_C2.z(), X_C2C1);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((*p - p_C1).norm(), 0.0, kExact * 150.0);
}

TEST(SlamGeometryTest, ParallelRaysHaveNoFinitePoint) {
  const Eigen::Isometry3d X_C2C1 =
      make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-1, 0, 0));
  const Eigen::Vector3d ray(0.1, 0.2, 1.0);
  const auto p = triangulate(ray, ray, X_C2C1);
  EXPECT_TRUE(!p.has_value() || p->norm() > 1e6);
}

TEST(SlamGeometryTest, ParallaxIsTheAngleBetweenTheRays) {
  const Eigen::Vector3d p(0, 0, 10);
  EXPECT_NEAR(parallax(p, Eigen::Vector3d(-10, 0, 0), Eigen::Vector3d(10, 0, 0)), M_PI / 2, 1e-12);
  EXPECT_NEAR(parallax(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), 0.0, 1e-12);
}

}  // namespace
}  // namespace skyobs::slam
