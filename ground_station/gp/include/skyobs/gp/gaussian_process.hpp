// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include "skyobs/gp/hyperparameter_optimizer.hpp"
#include "skyobs/gp/hyperparameters.hpp"
#include "skyobs/gp/robust_cholesky.hpp"
#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp {

/// Zero-mean GP regression of one wind component over (x, y, z, t) (thesis 1.2.1), with the
/// SE-ARD kernel plus noise of eq. 1.3. Samples are kept oldest first; the Cholesky factor
/// of K = K_f(X, X) + sigma_n^2 I is kept up to date: appending a sample costs O(n^2),
/// dropping the k oldest O(k n^2), changing the hyperparameters O(n^3).
///
/// Predictions are of the latent wind f (no measurement noise), eq. 1.2:
///   mean(x*) = k(x*, X) K^-1 y,   var(x*) = sigma_f^2 - k(x*, X) K^-1 k(X, x*).
class GaussianProcess {
 public:
  explicit GaussianProcess(const Hyperparameters& hyperparameters = {});

  /// Adds the measurement y at x. O(n^2), or O(n^3) when the sample nearly duplicates
  /// others and the factor must be redone with more jitter (see jitter()).
  /// @throws std::invalid_argument if x or y is not finite.
  void add_sample(const Input& x, double y);
  /// Drops the `count` oldest samples. @pre 0 <= count <= size().
  void remove_oldest(int count);
  /// Sets the hyperparameters and refactors, O(n^3).
  void set_hyperparameters(const Hyperparameters& hyperparameters);

  /// Learns the hyperparameters from the current samples (HyperparameterOptimizer, warm
  /// started at the current ones) and adopts the result if it is usable.
  OptimizerSummary optimize_hyperparameters(const OptimizerOptions& options = {});

  struct Prediction {
    double mean = 0.0;      ///< [m/s]
    double variance = 0.0;  ///< [m^2/s^2] in [0, sigma_f^2]
  };
  /// Posterior of f at x, eq. 1.2. The variance is clamped to [0, sigma_f^2], the bounds it
  /// has in exact arithmetic, against rounding.
  Prediction predict(const Input& x) const;
  /// Conditional covariance of f at new points given the samples, eq. 1.5:
  ///   Sigma_new|X = K_f(X_new, X_new) - K_f(X_new, X) K^-1 K_f(X, X_new),
  /// O(n m^2 + m n^2). Noise-free: eq. 1.6 adds the measurement noise.
  Eigen::MatrixXd conditional_covariance(const Inputs& X_new) const;
  /// Log marginal likelihood of the samples at the current hyperparameters (eq. 1.4), O(n).
  double log_marginal_likelihood() const;

  int size() const { return static_cast<int>(y_.size()); }
  const Inputs& inputs() const { return X_; }
  const Eigen::VectorXd& targets() const { return y_; }
  const Hyperparameters& hyperparameters() const { return kernel_.hyperparameters(); }
  const SeArdKernel& kernel() const { return kernel_; }
  /// Jitter currently on the diagonal of K (0 if none was needed).
  double jitter() const { return cholesky_.jitter(); }

 private:
  void refactor();
  void update_alpha();

  SeArdKernel kernel_;
  Inputs X_;
  Eigen::VectorXd y_;
  RobustCholesky cholesky_;
  Eigen::VectorXd alpha_;  // K^-1 y
};

}  // namespace skyobs::gp
