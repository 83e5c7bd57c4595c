// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// A similarity of Sim(3): x -> s R x + t (the pose with scale of monocular loop closing,
/// Strasdat et al. 2010).
struct Sim3 {
  double s = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Sim3() = default;
  Sim3(double s_, const Eigen::Matrix3d& R_, const Eigen::Vector3d& t_) : s(s_), R(R_), t(t_) {}
  /// The rigid transform as a similarity of scale 1.
  explicit Sim3(const Eigen::Isometry3d& X) : s(1.0), R(X.linear()), t(X.translation()) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return s * (R * x) + t; }
  Sim3 operator*(const Sim3& o) const { return Sim3(s * o.s, R * o.R, s * (R * o.t) + t); }
  Sim3 inverse() const { return Sim3(1.0 / s, R.transpose(), -(R.transpose() * t) / s); }
  /// The camera pose a similarity S_CW stands for once the scale is divided out of the
  /// translation: X_CW = (R, t / s) (ORB-SLAM's correction of the keyframe poses).
  Eigen::Isometry3d to_isometry() const;
};

/// The similarity S minimising sum_i |S p_i - q_i|^2 (Horn 1987 with scale; Umeyama 1991).
/// @throws std::invalid_argument if the sizes differ or fewer than 3 points are given.
Sim3 align_sim3(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q);

/// Parameters of the Sim(3) RANSAC between two keyframes.
struct Sim3RansacConfig {
  int iterations = 300;    // [-]
  double chi2 = 9.21;      // [-] squared reprojection error in units of sigma^2 (chi2 99 %, 2 dof)
  int min_inliers = 20;    // [-]
  std::uint64_t seed = 5;  // [-] of the sampling
};

struct Sim3Result {
  bool success = false;
  Sim3 S12;                   // camera 2 frame -> camera 1 frame
  std::vector<bool> inliers;  // per correspondence
  int num_inliers = 0;
};

/// ORB-SLAM's Sim3Solver: the similarity S12 between two keyframes from map points matched
/// between them, p1_i (in camera 1) ~ S12 p2_i (in camera 2). RANSAC on minimal sets of 3
/// correspondences (Horn's closed form, align_sim3), inliers those that reproject in both
/// images within chi2 x sigma2: |pi(S12 p2) - z1|^2 < chi2 sigma1^2 and
/// |pi(S12^-1 p1) - z2|^2 < chi2 sigma2^2; the best hypothesis is refit on its inliers.
/// @param z1, z2 the keypoints [px]; sigma2_1, sigma2_2 their variances [px^2].
/// @throws std::invalid_argument if the sizes differ.
Sim3Result ransac_sim3(const std::vector<Eigen::Vector3d>& p1,
                       const std::vector<Eigen::Vector3d>& p2,
                       const std::vector<Eigen::Vector2d>& z1,
                       const std::vector<Eigen::Vector2d>& z2, const std::vector<double>& sigma2_1,
                       const std::vector<double>& sigma2_2, const PinholeCamera& cam,
                       const Sim3RansacConfig& config = Sim3RansacConfig{});

/// ORB-SLAM's OptimizeSim3: refines S12 on the reprojection errors of the correspondences in
/// both images, |pi(S12 p2_i) - z1_i|^2 / sigma1_i^2 + |pi(S12^-1 p1_i) - z2_i|^2 / sigma2_i^2,
/// Huber loss of threshold sqrt(chi2), over (angle-axis, t, ln s); a first pass on the
/// correspondences flagged in `use` (RANSAC's inliers), then a second on all those within
/// chi2 in both images (and in front of both cameras) after it. The result's inliers are
/// those within chi2 after the second pass; success when there are at least
/// config.min_inliers of them.
///
/// Why: Horn's closed form (ransac_sim3) fits the points in 3-D, where the depth of a
/// monocular map point is far less certain than its direction (at 150 m over a flat field,
/// a point triangulated from keyframes a few metres apart is metres off along its ray but a
/// pixel off across it); fitting the pixels takes the similarity from the directions. An
/// estimate from the 3-D fit alone can be metres wrong between adjacent legs of a
/// boustrophedon, and its loop then makes the map worse (docs/results/slam_tuning.md).
/// Single-threaded Ceres, deterministic.
/// @throws std::invalid_argument if the sizes differ.
Sim3Result refine_sim3(const Sim3& S12, const std::vector<Eigen::Vector3d>& p1,
                       const std::vector<Eigen::Vector3d>& p2,
                       const std::vector<Eigen::Vector2d>& z1,
                       const std::vector<Eigen::Vector2d>& z2, const std::vector<double>& sigma2_1,
                       const std::vector<double>& sigma2_2, const std::vector<bool>& use,
                       const PinholeCamera& cam,
                       const Sim3RansacConfig& config = Sim3RansacConfig{}, int iterations = 10);

/// A relative similarity measured between two keyframes of the pose graph.
struct Sim3Edge {
  long i = -1;
  long j = -1;
  Sim3 S_ij;            // S_iW S_jW^-1 when measured
  double weight = 1.0;  // [-] of the residual
};

/// What the pose-graph optimisation did.
struct Sim3GraphSummary {
  double initial_cost = 0.0;  // [-] 0.5 sum |r|^2
  double final_cost = 0.0;
  int iterations = 0;
};

/// ORB-SLAM's OptimizeEssentialGraph with Ceres: minimises over the similarities S_iW (the
/// keyframes not in `fixed`) the sum over edges of weight x |r_ij|^2 with
///   r_ij = (log(R_E), t_E, ln s_E),  E = S_ij S_jW S_iW^-1
/// (the error similarity; zero when the poses agree with the measurement), each S
/// parameterised by (angle-axis, t, ln s) so that the scale stays positive: the seven degrees
/// of freedom of monocular drift (Strasdat et al. 2010). Single-threaded, deterministic.
/// @throws std::invalid_argument if an edge names a keyframe absent from S_iW.
Sim3GraphSummary optimize_sim3_graph(std::map<long, Sim3>* S_iW, const std::vector<Sim3Edge>& edges,
                                     const std::set<long>& fixed, int iterations = 20);

}  // namespace skyobs::slam
