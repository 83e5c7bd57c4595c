// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace skyobs::error_model {

/// Pinhole intrinsics: u = fx x_C / z_C + cx, v = fy y_C / z_C + cy, in pixels, for a point
/// x_C in the camera frame C (z_C along the optical axis, > 0 in front).
struct PinholeIntrinsics {
  double fx = 0.0;  ///< [px]
  double fy = 0.0;  ///< [px]
  double cx = 0.0;  ///< [px]
  double cy = 0.0;  ///< [px]
};

/// One keyframe of a monocular map M: the pose X_CM of the map in the camera frame,
/// x_C = R_CM x_M + p_CM (ORB-SLAM's Tcw). Its position in M is p_MK = -R_CM^T p_CM.
struct BaKeyframe {
  Eigen::Matrix3d R_CM = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_CM = Eigen::Vector3d::Zero();  ///< [map units]
};

/// Pixel measurement of landmark `point` in keyframe `keyframe`.
struct BaObservation {
  int keyframe = 0;
  int point = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< [px]
  /// [px] standard deviation of this measurement's coordinates (a SLAM weights each by its
  /// pyramid level: ORB-SLAM's 1.2^level); 0 takes BundleAdjustmentDescription::pixel_sigma.
  double sigma = 0.0;
};

/// The similarity that maps the monocular map frame onto the world W (ENU):
/// p_W = scale R_WM p_M + p_WM (the alignment the graph snapshots already apply to their
/// p_WK_estimate).
struct MapToWorld {
  double scale = 1.0;  ///< [m / map unit]
  Eigen::Matrix3d R_WM = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WM = Eigen::Vector3d::Zero();  ///< [m]
};

/// A bundle-adjustment problem as the SLAM left it (no SLAM type: plain values), at the
/// estimate where the Hessian is evaluated.
struct BundleAdjustmentDescription {
  PinholeIntrinsics intrinsics;
  double pixel_sigma = 1.0;  ///< [px] standard deviation of each image coordinate (default)
  std::vector<BaKeyframe> keyframes;
  std::vector<Eigen::Vector3d> p_M_points;  ///< [map units] landmarks in M
  std::vector<BaObservation> observations;
  MapToWorld map_to_world;
};

/// How the 7 gauge freedoms of monocular bundle adjustment (a similarity of M) are taken
/// out of the covariance (see compute_hessian_baseline()).
enum class BaselineGauge {
  /// The default, and what the error model is compared with: the covariance of the keyframe
  /// positions after a least-squares similarity alignment onto the truth, which is how
  /// e_kl is measured (the graph snapshots align the SLAM estimate on W before computing
  /// it). Gauge invariant: it does not depend on which keyframe or coordinate defines M.
  kSimilarityAligned,
  /// Keyframe 0's pose and keyframe 1's largest baseline coordinate held fixed, as a
  /// monocular SLAM initialises its map. The uncertainty then grows from keyframe 0: a
  /// pair far from it gets the drift of the whole map, which the alignment of the snapshot
  /// removed from e_kl; scored against e_kl this is pessimistic by construction (on the crop
  /// dataset every pair falls within 1 sigma). Kept for comparison and tests.
  kFirstKeyframe,
};

/// The Hessian baseline: the covariance of the keyframe positions that the
/// bundle adjustment's Gauss-Newton Hessian J^T J implies, which thesis 3.2 argues against
/// and the learned model is compared with.
struct HessianBaseline {
  /// [m^2] joint covariance of the keyframe positions p_WK in W, 3K x 3K, symmetric PSD;
  /// block (k, l) is Cov(p_Wk, p_Wl), in the gauge asked for (BaselineGauge): with
  /// kFirstKeyframe keyframe 0's block is zero; with kSimilarityAligned the matrix has the
  /// 7 infinitesimal similarities of the keyframe positions in its null space (rank 3K - 7).
  Eigen::MatrixXd position_covariance_W;

  int num_keyframes() const { return static_cast<int>(position_covariance_W.rows() / 3); }
  /// [m^2] Cov(p_Wk - p_Wl) = S_kk + S_ll - S_kl - S_lk.
  /// @throws std::out_of_range on a keyframe index out of range.
  Eigen::Matrix3d relative_covariance(int k, int l) const;
  /// [m] K x K, sigma_kl = sqrt(trace(Cov(p_Wk - p_Wl)) / 3), zero diagonal: the scale of
  /// the Maxwell law that the learned model assumes for e_kl = |p^_k - p^_l - (p_k - p_l)|
  /// (error_distribution.hpp). If d = p^_k - p^_l - (p_k - p_l) ~ N(0, C), E|d|^2 = trace C,
  /// and an isotropic N(0, sigma^2 I_3) with the same mean square has sigma^2 = trace C / 3;
  /// the baseline is then scored by exactly the law and the calibration table the model is
  /// (thesis fig. 3.22), so the two columns compare like with like.
  Eigen::MatrixXd sigma() const;
};

/// Computes the Hessian baseline: the Gauss-Newton information J^T J (Jacobians by Ceres'
/// autodiff), the landmarks marginalised exactly by their Schur complement (nothing is
/// dropped), the gauge-fixed pose information inverted densely (Eigen LLT). Bit for bit
/// reproducible (Ceres' Covariance with SPARSE_QR agrees to ~1e-14 but varies in the last
/// bits between calls in one process, and is several times slower:
/// docs/results/slam_tuning.md).
///
/// Residuals: r = (pi(R_CM p_M + p_CM) - uv) / sigma per observation (its own sigma, else
/// pixel_sigma), so that J^T J is the Fisher information and its inverse the covariance;
/// parameters: per keyframe a rotation increment of R_CM (the chart of Ceres'
/// EigenQuaternionManifold) and its position p_MK, per landmark p_M.
///
/// Gauge: monocular BA is defined up to a similarity of M (7 dof: rotation, translation,
/// scale), so J^T J is singular until 7 are fixed. The inversion first fixes them as a
/// monocular SLAM does: the first keyframe's pose is held constant (it defines M, as
/// ORB-SLAM's initial keyframe does), and the scale by holding constant the coordinate of
/// keyframe 1's position along which it is farthest from keyframe 0 (ORB-SLAM's two-view
/// initialisation). That covariance C0 (kFirstKeyframe) depends on the choice; the
/// covariances in any other gauge differ from it only along the infinitesimal similarities
/// of the positions, dp_k = t + w x p_k + lambda p_k, the columns of G (3K x 7).
///
/// kSimilarityAligned (default) then projects them out: e_kl is measured after the
/// least-squares (Umeyama) similarity fit of the estimated positions onto the true ones,
/// whose residual is, to first order, P d with d the position error and
///   P = I - G (G^T G)^-1 G^T  (orthogonal projector off the similarities, 3K x 3K),
/// so Cov(aligned positions) = P C0 P, the same whatever gauge C0 was computed in (P G = 0),
/// and Cov(p_k - p_l) is read from it as before. The thesis compares with no baseline, so
/// the alignment is skyobs' choice: positions only, every keyframe weighted alike, as the
/// ATE's Umeyama fit. The snapshots' alignment (crop_snapshot.cpp) also fits each camera's
/// optical axis, which pins the rotation about a straight leg a little better; that
/// second-order difference is neglected. Keyframes on one line leave the rotation about it without
/// effect on the positions: G then has rank 6 and P removes 6 directions (a rank-revealing
/// QR, deterministic).
///
/// Covariances are computed in M and expressed in W: Cov_W = s^2 R_WM Cov_M R_WM^T; the
/// projection is applied in W, on G of the positions p_WK = s R_WM p_MK + p_WM (the span of
/// G is the same in M and W).
///
/// @throws std::invalid_argument on fewer than 2 keyframes, indices out of range, a
///   non-positive sigma or focal length, non-finite values, a point behind a camera that
///   observes it, or keyframes 0 and 1 at the same position (no scale); std::runtime_error
///   when J^T J is rank deficient or ill-conditioned (e.g. a landmark seen once, a keyframe
///   without observations) or the result is not finite: never NaN.
HessianBaseline compute_hessian_baseline(const BundleAdjustmentDescription& ba,
                                         BaselineGauge gauge = BaselineGauge::kSimilarityAligned);

/// The orthogonal projector P = I - Q Q^T off the infinitesimal similarities of the points
/// p (Q an orthonormal basis of the span of G, see compute_hessian_baseline()), 3K x 3K.
/// @throws std::invalid_argument on fewer than 3 points or points all at one place.
Eigen::MatrixXd similarity_projector(const std::vector<Eigen::Vector3d>& p);

/// A synthetic bundle adjustment, for tests and benchmarks: a down-looking camera (fx = fy
/// = 500 px, 640 x 480 px) flies a boustrophedon of legs along x at `altitude` above
/// landmarks spread on the ground (|z| <= 2 m), every landmark inside the image observed
/// with N(0, pixel_sigma^2) noise; landmarks seen fewer than twice are dropped. The map
/// frame M is W rotated by 0.3 rad about z and shrunk by `scale` (map_to_world undoes it).
struct SyntheticBundleAdjustmentConfig {
  int num_keyframes = 20;
  int keyframes_per_leg = 10;
  double keyframe_spacing = 20.0;  ///< [m] along a leg
  double leg_spacing = 60.0;       ///< [m] between legs
  double altitude = 100.0;         ///< [m]
  int num_points = 400;            ///< landmarks drawn over the flown area (before dropping)
  double pixel_sigma = 1.0;        ///< [px]
  double scale = 2.0;              ///< [m / map unit]
};
/// Also returns the true keyframe positions p_WK when p_WK_truth is not null.
BundleAdjustmentDescription make_synthetic_bundle_adjustment(
    const SyntheticBundleAdjustmentConfig& config, std::uint64_t seed,
    std::vector<Eigen::Vector3d>* p_WK_truth = nullptr);

}  // namespace skyobs::error_model
