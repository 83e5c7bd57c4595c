// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::gp {

/// T-optimality value of m new measurements (thesis eq. 1.6):
///
///   v_T = tr([Sigma_new|X + sigma_n^2 I]^-1),
///
/// Sigma_new|X from GaussianProcess::conditional_covariance (eq. 1.5). Note the direction:
/// v_T is the trace of the inverse of the predicted covariance of the measurements, so it
/// is *smaller* for more informative points (m / (sigma_f^2 + sigma_n^2) for independent
/// points of an empty model, up to m / sigma_n^2 where the model is already certain). The
/// normalisation of eq. 1.8 anchors the best trajectory at 1 whichever way v_T runs, so
/// U_I is right; compare raw v_T values with that in mind.
/// @throws std::invalid_argument if Sigma is not square or sigma_n <= 0.
double t_optimality(const Eigen::MatrixXd& conditional_covariance, double sigma_n);

/// D-optimality value, thesis 1.2.3: log det of the information matrix,
///
///   v_D = log det([Sigma_new|X + sigma_n^2 I]^-1) = -log det(Sigma_new|X + sigma_n^2 I);
///
/// like v_T, smaller for more informative points.
double d_optimality(const Eigen::MatrixXd& conditional_covariance, double sigma_n);

}  // namespace skyobs::gp
