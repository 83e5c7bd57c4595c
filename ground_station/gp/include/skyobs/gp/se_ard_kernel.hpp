// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include "skyobs/gp/hyperparameters.hpp"

namespace skyobs::gp {

/// The kernel is truncated to exactly 0 where exp(-r^2 / 2) < e^-46 ~ 1e-20, r^2 / 2 > 46:
/// such entries are below double precision next to the diagonal, and left alone they
/// underflow into subnormal numbers that slow the Cholesky factorisation down by an order
/// of magnitude (docs/results/slam_tuning.md). The
/// truncated matrix differs from the exact one by at most 1e-20 sigma_f^2 per entry.
inline constexpr double kMaxHalfSquaredDistance = 46.0;  // [-]

/// Rows are GP inputs (x, y, z, t): [m] [ENU] position and [s] time.
using Inputs = Eigen::Matrix<double, Eigen::Dynamic, kInputDim>;

/// The noise-free part of the kernel of thesis eq. 1.3, the covariance of the latent wind f:
///
///   k_f(a, b) = sigma_f^2 exp(-1/2 sum_d (a_d - b_d)^2 / l_d^2).
///
/// The noise term delta_ij sigma_n^2 belongs to measurements, not to inputs, so callers add
/// it where a matrix is over measured samples (GaussianProcess, LogMarginalLikelihood).
class SeArdKernel {
 public:
  /// @throws std::invalid_argument unless all hyperparameters are finite and > 0.
  explicit SeArdKernel(const Hyperparameters& hyperparameters);

  const Hyperparameters& hyperparameters() const { return hyperparameters_; }

  /// k_f(a, b).
  double operator()(const Input& a, const Input& b) const;
  /// [k_f(A_i, B_j)]_ij, rows(A) x rows(B).
  Eigen::MatrixXd matrix(const Inputs& A, const Inputs& B) const;
  /// [k_f(A_i, b)]_i.
  Eigen::VectorXd column(const Inputs& A, const Input& b) const;
  /// k_f(x, x) = sigma_f^2, the prior variance of f.
  double prior_variance() const { return hyperparameters_.sigma_f * hyperparameters_.sigma_f; }
  /// sigma_n^2, the measurement noise variance.
  double noise_variance() const { return hyperparameters_.sigma_n * hyperparameters_.sigma_n; }

 private:
  Hyperparameters hyperparameters_;
  Input inverse_squared_length_scales_;  // diagonal of M
};

}  // namespace skyobs::gp
