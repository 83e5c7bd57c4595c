// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skyobs::slam {

/// The similarity that best maps one trajectory onto another, and the residual error.
struct AlignedError {
  double scale = 1.0;                               // [-] s
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // R_WM
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // [m] p_WM
  double ate_rmse = 0.0;                            // [m] sqrt(mean |s R p_M + t - p_W|^2)
  double ate_max = 0.0;                             // [m]
  double trajectory_length = 0.0;                   // [m] of the ground truth
};

/// Absolute trajectory error after Sim(3) alignment (Umeyama 1991, as evo's `evo_ape
/// --align --correct_scale`): finds (s, R, t) minimising sum_i |s R p_M_i + t - p_W_i|^2
/// between the estimated positions p_M (SLAM map frame) and the ground truth p_W, then
/// the RMSE and maximum of the residuals.
/// @throws std::invalid_argument if the sizes differ or fewer than 3 positions are given.
AlignedError absolute_trajectory_error(const std::vector<Eigen::Vector3d>& p_M,
                                       const std::vector<Eigen::Vector3d>& p_W);

}  // namespace skyobs::slam
