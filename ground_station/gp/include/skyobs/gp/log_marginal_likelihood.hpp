// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include "skyobs/gp/hyperparameters.hpp"
#include "skyobs/gp/robust_cholesky.hpp"
#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp {

/// The log marginal likelihood of a fixed training set as a function of the log
/// hyperparameters theta = log(l_x, l_y, l_z, l_t, sigma_f, sigma_n), thesis eq. 1.4:
///
///   L(theta) = -1/2 y^T K^-1 y - 1/2 log|K| - n/2 log(2 pi),
///   K = K_f + sigma_n^2 I,  K_f,ij = sigma_f^2 exp(-1/2 sum_d D_d,ij / l_d^2),
///   D_d,ij = (X_id - X_jd)^2,
///
/// and its gradient (Rasmussen & Williams eq. 5.9), with alpha = K^-1 y, W = alpha alpha^T - K^-1:
///
///   dL/dlog l_d     = 1/2 sum_ij W_ij K_f,ij D_d,ij / l_d^2,
///   dL/dlog sigma_f = sum_ij W_ij K_f,ij,
///   dL/dlog sigma_n = sigma_n^2 tr(W).
///
/// One evaluation costs one Cholesky factorisation (Eigen's blocked LLT, n^3/3 flops) and,
/// with the gradient, the inverse from it (cholesky_inverse_in_place, 2n^3/3), plus O(n^2) for
/// the kernel and the gradient sums, D_d recomputed from X in both (cheaper than reading
/// it back from memory). When K is not numerically positive definite, the jitter of
/// RobustCholesky is added to its diagonal (last_jitter()); the gradient is then that of
/// the jittered likelihood, the jitter held constant. The object keeps its n x n
/// workspaces between evaluations (allocated once, by the constructor and the first
/// evaluation): construct one per training set and reuse it.
class LogMarginalLikelihood {
 public:
  /// @param X training inputs, one row per sample (x, y, z, t)
  /// @param y training targets, y.size() == X.rows()
  /// @throws std::invalid_argument on mismatched sizes or non-finite values.
  LogMarginalLikelihood(const Inputs& X, const Eigen::VectorXd& y);

  /// L(theta) and, if gradient is not null, dL/dtheta. Never NaN for finite theta.
  /// @throws std::invalid_argument if theta is not finite.
  double evaluate(const LogHyperparameters& log_theta, LogHyperparameters* gradient = nullptr);

  int num_samples() const { return static_cast<int>(y_.size()); }
  /// The likelihood of every stride-th sample (samples 0, stride, 2 stride, ...): in the
  /// mapper's time-ordered set, the same paths at a stride-th of the sampling rate.
  /// @throws std::invalid_argument if stride < 1.
  LogMarginalLikelihood subsample(int stride) const;
  /// Jitter added to K's diagonal at the last evaluation (0 if none was needed).
  double last_jitter() const { return cholesky_.jitter(); }
  /// Number of evaluate() calls so far.
  int evaluations() const { return evaluations_; }

 private:
  Inputs X_;
  Eigen::VectorXd y_;
  Eigen::MatrixXd K_;  // lower triangle of K (its diagonal holds K_ii)
  RobustCholesky cholesky_;
  Eigen::VectorXd alpha_;              // K^-1 y
  Eigen::MatrixXd K_inverse_;          // lower triangle of K^-1
  Eigen::MatrixXd inverse_workspace_;  // for cholesky_inverse_in_place
  Eigen::ArrayXd gradient_terms_;      // W_ij K_f,ij of one column
  int evaluations_ = 0;
};

}  // namespace skyobs::gp
