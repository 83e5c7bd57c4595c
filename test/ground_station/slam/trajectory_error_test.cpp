// SPDX-License-Identifier: MIT
#include "skyobs/slam/trajectory_error.hpp"

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

TEST(SlamTrajectoryErrorTest, RecoversAKnownSimilarity) {
  std::vector<Eigen::Vector3d> p_W, p_M;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(100.0, -20.0, 150.0);
  const double s = 150.0;  // SLAM units of median depth 1 at 150 m
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d p(0.01 * k, 0.002 * k * k / 50.0, 0.0001 * k);
    p_M.push_back(p);
    p_W.push_back(s * R * p + t);
  }
  const AlignedError e = absolute_trajectory_error(p_M, p_W);
  EXPECT_NEAR(e.scale, s, 1e-6 * s);
  EXPECT_TRUE(e.R.isApprox(R, 1e-6));
  EXPECT_NEAR(e.ate_rmse, 0.0, 1e-6);
  EXPECT_NEAR(e.trajectory_length, (p_W.back() - p_W.front()).norm(), 0.05 * e.trajectory_length);
}

TEST(SlamTrajectoryErrorTest, RmseOfIsotropicNoiseIsItsScale) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<Eigen::Vector3d> p_W, p_M;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(1.5 * k, 30.0 * std::sin(0.01 * k), 150.0);
    p_W.push_back(p);
    p_M.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const AlignedError e = absolute_trajectory_error(p_M, p_W);
  EXPECT_NEAR(e.ate_rmse, 0.1 * std::sqrt(3.0), 0.01);
}

std::vector<Eigen::Vector3d> read_tum_positions(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Eigen::Vector3d> p;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t = 0, x = 0, y = 0, z = 0;
    ss >> t >> x >> y >> z;
    p.emplace_back(x, y, z);
  }
  return p;
}

// A committed pair (the keyframes of 30 s of skyobs crop on crop_ring, in the SLAM map
// frame and the truth, TUM files) and what evo 1.38.1 says of it (evo_ape.txt, computed with
// `evo_ape tum truth.tum estimate.tum --align --correct_scale` through evo's Python API).
TEST(SlamTrajectoryErrorTest, AgreesWithEvoOnACommittedPair) {
  const std::string dir = std::string(SKYOBS_SLAM_TEST_DATA_DIR) + "/evo_pair/";
  const auto p_W = read_tum_positions(dir + "truth.tum");
  const auto p_M = read_tum_positions(dir + "estimate.tum");
  ASSERT_EQ(p_W.size(), 31u);
  std::ifstream in(dir + "evo_ape.txt");
  std::string line, key;
  std::getline(in, line);  // comment
  double evo_rmse = 0, evo_max = 0;
  in >> key >> evo_rmse >> key >> evo_max;
  ASSERT_GT(evo_rmse, 0.0);
  const AlignedError e = absolute_trajectory_error(p_M, p_W);
  EXPECT_GT(e.scale, 100.0);  // a monocular map: median depth 1 for 150 m
  EXPECT_NEAR(e.ate_rmse, evo_rmse, 1e-9);
  EXPECT_NEAR(e.ate_max, evo_max, 1e-9);
}

TEST(SlamTrajectoryErrorTest, RejectsMismatchedInput) {
  EXPECT_THROW(absolute_trajectory_error({Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(
      absolute_trajectory_error(std::vector<Eigen::Vector3d>(4), std::vector<Eigen::Vector3d>(5)),
      std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
