// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// Parameters of the two-view initialisation (ORB-SLAM's Initializer).
struct InitializerConfig {
  double sigma = 1.0;              // [px] keypoint noise at level 0
  double min_parallax_deg = 1.0;   // [deg] median parallax of the triangulated points
  int min_triangulated = 80;       // [-]
  double homography_ratio = 0.45;  // [-] R_H above which the homography is chosen
  double ambiguity_ratio = 0.75;   // [-] second-best / best good points that is ambiguous

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Result of the two-view reconstruction.
struct TwoViewResult {
  enum class Model { kNone, kHomography, kFundamental };
  bool success = false;
  std::string message;  // why it failed, or what was chosen
  Model model = Model::kNone;
  double score_ratio = 0.0;                                  // [-] R_H = S_H / (S_H + S_F)
  Eigen::Isometry3d X_C2C1 = Eigen::Isometry3d::Identity();  // |t| = 1
  std::vector<Eigen::Vector3d> p_C1;  // per match, the triangulated point in camera 1
  std::vector<bool> triangulated;     // per match
  int num_triangulated = 0;
  double parallax_deg = 0.0;  // [deg] median parallax of the triangulated points
};

/// Reconstructs two views from matched pixels (ORB-SLAM's Initializer, Mur-Artal 2015
/// sec. IV): fits a homography H and a fundamental matrix F (OpenCV RANSAC, which draws
/// from a generator of fixed seed, so the result is a function of the input), scores each on
/// all matches with the symmetric transfer errors
///   S_M = sum_i rho(d2_cr(x1, x2)) + rho(d2_rc(x1, x2)),  rho(d2) = T_H - d2 if d2 < T_M else 0
/// (T_H = 5.99, T_F = 3.84: chi2 95 % for 2 and 1 dof, d2 in units of sigma^2), picks H if
/// R_H = S_H / (S_H + S_F) > homography_ratio, decomposes it (Malis & Vargas, via
/// cv::decomposeHomographyMat) or E = K^T F K, and keeps the solution with the most points
/// in front of both cameras with a low reprojection error, provided no other keeps
/// ambiguity_ratio of its points, the median parallax reaches min_parallax_deg and at least
/// min_triangulated points are triangulated.
///
/// The planar two-fold ambiguity (Faugeras & Lustman 1988) does not stall the crop mission:
/// for a camera translating parallel to the ground, the false decomposition has its plane
/// normal along the baseline, which puts about half the points behind a camera (tested).
/// @param x1, x2 pixel positions of the matches in views 1 and 2 (same length).
/// @param sigma2 [px^2] per match, the variance of the keypoints (level scale squared).
/// @throws std::invalid_argument if the lengths differ.
TwoViewResult reconstruct_two_views(const std::vector<Eigen::Vector2d>& x1,
                                    const std::vector<Eigen::Vector2d>& x2,
                                    const std::vector<double>& sigma2, const PinholeCamera& cam,
                                    const InitializerConfig& config = InitializerConfig{});

/// ORB-SLAM's model scores (see reconstruct_two_views), exposed for testing.
double homography_score(const Eigen::Matrix3d& H21, const std::vector<Eigen::Vector2d>& x1,
                        const std::vector<Eigen::Vector2d>& x2, const std::vector<double>& sigma2);
double fundamental_score(const Eigen::Matrix3d& F21, const std::vector<Eigen::Vector2d>& x1,
                         const std::vector<Eigen::Vector2d>& x2, const std::vector<double>& sigma2);

}  // namespace skyobs::slam
