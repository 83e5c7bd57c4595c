// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::gp {

/// Which training samples stay in the model (thesis 1.2.2, 1.4.1.3): an older sample x_o
/// is dropped when its temporal correlation with the newest x_n, spatial coordinates set to
/// zero, is below h_tol,
///
///   rho(x_n, x_o) = exp(-1/2 (t_n - t_o)^2 / l_t^2) < h_tol,
///
/// but every sample stays at least min_age. So a sample is dropped when it is older than
///
///   max(min_age, l_t sqrt(-2 log h_tol)).
///
/// Departure from the thesis: it writes the test on the kernel value k(x_n, x_o), which is
/// sigma_f^2 rho. A threshold on a covariance in m^2/s^2 would make retention depend on the
/// wind's amplitude: with sigma_f at its e^-10 bound every sample would go after min_age,
/// with sigma_f = 4 m/s (the thesis' early values, 1.4.2) none before 2.9 l_t. The
/// correlation rho keeps the stated intent, a memory that adapts to the temporal length
/// scale; with the three wind GPs sharing one training set, pass the largest of their l_t.
class SampleRetention {
 public:
  struct Options {
    double h_tol = 0.1;     ///< [-] correlation tolerance, in (0, 1)
    double min_age = 60.0;  ///< [s] minimum time a sample stays, >= 0
  };

  /// The thesis' values: h_tol = 0.1, min_age = 60 s.
  SampleRetention();
  /// @throws std::invalid_argument unless 0 < h_tol < 1 and min_age >= 0 (finite).
  explicit SampleRetention(const Options& options);

  /// [s] Age beyond which a sample is dropped, for the time length scale l_t [s] > 0.
  double max_age(double l_t) const;

  /// Number of leading samples to drop from `times` (sample times [s], oldest first, as a
  /// GaussianProcess keeps them), the newest sample being at t_newest [s].
  /// @pre times is non-decreasing.
  int count_expired(const Eigen::VectorXd& times, double t_newest, double l_t) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace skyobs::gp
