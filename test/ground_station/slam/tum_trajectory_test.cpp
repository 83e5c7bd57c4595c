// SPDX-License-Identifier: MIT
#include "skyobs/slam/tum_trajectory.hpp"

#include <sstream>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

TEST(SlamTumTrajectoryTest, WritesTimePositionAndQuaternion) {
  StampedPose a;
  a.utime = 1500000;
  a.X_MC.translation() = Eigen::Vector3d(1.0, -2.5, 0.125);
  StampedPose b;
  b.utime = 1593750;
  // A rotation whose Eigen quaternion may come out with w < 0: written with w >= 0.
  b.X_MC.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d(0.0, 0.6, 0.8)).toRotationMatrix();
  std::ostringstream out;
  write_tum(out, {a, b});
  std::istringstream in(out.str());
  double t, x, y, z, qx, qy, qz, qw;
  ASSERT_TRUE(in >> t >> x >> y >> z >> qx >> qy >> qz >> qw);
  EXPECT_DOUBLE_EQ(t, 1.5);
  EXPECT_DOUBLE_EQ(x, 1.0);
  EXPECT_DOUBLE_EQ(y, -2.5);
  EXPECT_DOUBLE_EQ(z, 0.125);
  EXPECT_DOUBLE_EQ(qw, 1.0);
  ASSERT_TRUE(in >> t >> x >> y >> z >> qx >> qy >> qz >> qw);
  EXPECT_DOUBLE_EQ(t, 1.59375);
  EXPECT_GE(qw, 0.0);
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  EXPECT_NEAR(q.norm(), 1.0, 1e-8);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(b.X_MC.linear(), 1e-7));
  EXPECT_FALSE(in >> t);
}

}  // namespace
}  // namespace skyobs::slam
