// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::gp {

/// Number of GP inputs: (x, y, z, t), ENU metres and seconds.
inline constexpr int kInputDim = 4;
/// Number of hyperparameters: l_x, l_y, l_z, l_t, sigma_f, sigma_n.
inline constexpr int kNumHyperparameters = kInputDim + 2;

using Input = Eigen::Matrix<double, kInputDim, 1>;
/// Hyperparameters in log space, the optimiser's variables:
/// (log l_x, log l_y, log l_z, log l_t, log sigma_f, log sigma_n).
using LogHyperparameters = Eigen::Matrix<double, kNumHyperparameters, 1>;

/// Hyperparameters of the squared-exponential ARD kernel with additive noise (thesis eq. 1.3):
///
///   k(x_i, x_j) = sigma_f^2 exp(-1/2 (x_i - x_j)^T M (x_i - x_j)) + delta_ij sigma_n^2,
///   M = diag(l_x, l_y, l_z, l_t)^-2.
///
/// (The thesis prints M = I^-2 I; the intended M = diag(l)^-2 is what its library, like
/// every ARD kernel, uses.)
struct Hyperparameters {
  Input length_scales = Input::Constant(10.0);  ///< [m, m, m, s] l_x, l_y, l_z, l_t, > 0
  double sigma_f = 1.0;                         ///< [m/s] process standard deviation, > 0
  double sigma_n = 0.1;                         ///< [m/s] noise standard deviation, > 0

  /// The optimiser's variables. @throws std::invalid_argument unless every value is finite
  /// and > 0.
  LogHyperparameters to_log() const;
  static Hyperparameters from_log(const LogHyperparameters& log_theta);
};

/// Box bounds on the hyperparameters, thesis 1.4.1.3: length scales in [1, e^5] (m, resp. s),
/// sigma_f and sigma_n in [e^-10, e^10] (m/s). The optimiser works in log space, where the
/// box is [log lower, log upper].
struct HyperparameterBounds {
  LogHyperparameters log_lower = (LogHyperparameters() << 0, 0, 0, 0, -10, -10).finished();
  LogHyperparameters log_upper = (LogHyperparameters() << 5, 5, 5, 5, 10, 10).finished();

  /// @throws std::invalid_argument unless lower <= upper, all finite.
  void validate() const;
  /// log_theta clamped into the box.
  LogHyperparameters clamp(const LogHyperparameters& log_theta) const;
};

}  // namespace skyobs::gp
