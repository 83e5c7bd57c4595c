// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>

#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/gp/information_normalizer.hpp"
#include "skyobs/gp/robust_cholesky.hpp"
#include "skyobs/gp/se_ard_kernel.hpp"
#include "skyobs/planner/models.hpp"

namespace skyobs::planner {

/// The planner's WindModel over the three wind GPs of the mapper (thesis 1.2): the
/// posterior mean of eq. 1.2, mean(x*) = k_f(x*, X) K^-1 y, per component.
///
/// A snapshot: K^-1 y is computed at construction (O(n^3) per GP, once per model update)
/// and each mean_wind costs 3 n vectorised exponentials, the planner's inner loop. The GPs
/// are copied from, not referenced. Not thread-safe (a cache of per-time factors).
///
/// For speed the spatial kernel and the sum are evaluated in single precision (twice the
/// SIMD lanes; the planner's hot spot), on positions taken relative to the samples' mean:
/// the mean wind is then within about 1e-5 of sum_s |w_s k_s| (tested against
/// gp::GaussianProcess::predict to 1e-4 m/s), far below the GP's own uncertainty.
/// (gp::GaussianProcess keeps K^-1 y but does not expose it; with an accessor the construction
/// would be O(n).)
class GpWindModel : public WindModel {
 public:
  /// @param gp_x, gp_y, gp_z GPs of the east, north and up wind [m/s].
  GpWindModel(const gp::GaussianProcess& gp_x, const gp::GaussianProcess& gp_y,
              const gp::GaussianProcess& gp_z);
  Eigen::Vector3d mean_wind(const Eigen::Vector3d& p_W, double t) const override;

 private:
  struct Component {
    Eigen::ArrayXXd scaled_inputs;  // n x 4, inputs / length scales
    Eigen::Array4d inverse_length_scales;
    Eigen::VectorXd weights;       // sigma_f^2 K^-1 y
    Eigen::Array3d origin;         // mean scaled position of the samples
    Eigen::ArrayXXf scaled_space;  // n x 3, scaled positions - origin, single precision
  };
  static Component snapshot(const gp::GaussianProcess& gp);
  // The weights times the time factor exp(-1/2 ((t - t_s) / l_t)^2) of every sample, per
  // component, at time t: a plan asks for the wind at only m distinct times, so this
  // leaves three dimensions of the kernel to evaluate per call.
  const std::vector<Eigen::VectorXf>& time_weights(double t) const;
  std::vector<Component> components_;
  mutable std::vector<double> cached_times_;  // (not thread-safe)
  mutable std::vector<std::vector<Eigen::VectorXf>> cached_weights_;
  mutable Eigen::ArrayXf r2_;
};

/// The planner's InformationModel over one or more GPs (thesis eq. 1.8): for each GP,
///
///   v = v_T(Sigma_new|S) / N,   U_I,gp = InformationNormalizer(gp).utility(v),
///
/// Sigma_new|S the joint conditional covariance (eq. 1.5) of the fleet's N m new samples
/// and v_T its T-optimality (eq. 1.6); U_I is the mean of U_I,gp over the GPs. Dividing by
/// N compares the fleet's share per UAV with the anchors v_Tb, v_Tp of one UAV's m
/// samples: N independent UAVs score as the mean of their own utilities, and UAVs that
/// sample the same places score less, since their joint samples are correlated.
///
/// Departure from the thesis for speed (a plan evaluates U_I about 10^3 times): the new
/// samples are conditioned on a subset S of at most `max_conditioning_samples` samples of
/// each GP, those most correlated with what the fleet can reach (see prepare), instead of
/// on all n. With n <= max_conditioning_samples the result is exact; the samples left out
/// are the ones whose kernel with any reachable point is smallest, so it only
/// overestimates the information where many samples overlap. Cost per evaluation:
/// O(|S|^2 N m + (N m)^3) per GP.
class GpInformationModel : public InformationModel {
 public:
  struct Options {
    double airspeed = 15.0;              ///< [m/s] V, for the normalizer's anchors
    double sample_period = 1.0;          ///< [s] dt of the fleet's sampling
    int samples_per_uav = 20;            ///< m
    double max_climb_rate = 0.0;         ///< [m/s] V_zmax (FleetUtility::max_climb_rate), > 0
    int max_conditioning_samples = 100;  ///< |S| at most, >= 0
  };
  /// Copies what it needs from `gps` (at least one). Until prepare() is called, S is the
  /// newest max_conditioning_samples samples of each GP.
  /// @throws std::invalid_argument on an empty list, a null GP or bad options.
  GpInformationModel(const std::vector<const gp::GaussianProcess*>& gps, const Options& options);

  /// Chooses S per GP: the samples s with the smallest
  ///   min_j sum_d (max(0, |x_s,d - p_j,d| - reach) / l_d)^2 + (max(0, t0 - t_s) / l_t)^2
  /// over the starts (p_j, t0), i.e. the largest bound on their prior correlation with
  /// any point the fleet can reach; ties go to the newer sample. Refactors K_SS.
  void prepare(const SamplePoints& starts, double reach) override;
  double utility(const SamplePoints& X_new, int num_uavs) const override;

  /// |S| of GP k after the last prepare().
  int conditioning_size(int k) const { return static_cast<int>(components_[k].subset.rows()); }

 private:
  struct Component {
    gp::SeArdKernel kernel;
    gp::InformationNormalizer normalizer;
    gp::Inputs all_inputs;
    gp::Inputs subset;
    Eigen::ArrayXXd scaled_subset;  // subset / length scales
    gp::RobustCholesky factor;      // of K_f(S, S) + sigma_n^2 I
  };
  void factor(Component* c) const;
  // K_f(A, B) from inputs already divided by the length scales, into *K (resized only
  // when its shape changes), as gp::SeArdKernel::matrix computes it.
  static void kernel_matrix(const Eigen::ArrayXXd& A, const Eigen::ArrayXXd& B, double prior,
                            Eigen::MatrixXd* K);
  Options options_;
  std::vector<Component> components_;
  // Scratch of utility (not thread-safe).
  mutable Eigen::ArrayXXd scaled_new_;
  mutable Eigen::MatrixXd sigma_;
  mutable Eigen::MatrixXd V_;
};

}  // namespace skyobs::planner
