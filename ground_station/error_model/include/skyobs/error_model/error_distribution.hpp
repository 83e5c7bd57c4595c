// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <string>

namespace skyobs::error_model {

/// The distribution the model assumes for the relative error norm e_kl (thesis eq. 3.5)
/// given its predicted sigma_kl.
///
/// The thesis (eqs. 3.10-3.12) writes e ~ N(0, sigma^2) for a norm, which is >= 0: read
/// literally it is the half-normal |N(0, sigma^2)|, and its table 3.22 takes the expected
/// fractions of a 1-D normal, P(e <= k sigma) = erf(k / sqrt 2). But e is the norm of a 3-D
/// position error. If that error is N(0, sigma^2 I_3), as the Gaussian SLAM posterior and
/// isotropy give, then e / sigma follows the chi distribution with 3 degrees of freedom
/// (Maxwell), whose mass within 1 sigma is 0.20, not 0.68. A model fitted with the half-normal
/// to Maxwell data reports ~sqrt 3 times the per-axis sigma and cannot be calibrated at
/// every k (Maxwell tails are lighter, its bulk further out). skyobs therefore assumes
/// kMaxwell by default: sigma_kl is the per-axis standard deviation of the relative position
/// error; NLL and expected fractions below both follow from it. kHalfNormal reproduces the
/// thesis for comparison. Either way, the NLL and the calibration use the same distribution.
enum class ErrorDistribution {
  kMaxwell,     ///< e = |d|, d ~ N(0, sigma^2 I_3)
  kHalfNormal,  ///< e = |d|, d ~ N(0, sigma^2): the thesis, eq. 3.12
};

/// Negative log density of e given sigma, up to a term that does not depend on sigma:
///   Maxwell:      3 log sigma + e^2 / (2 sigma^2)   (dropped: -2 log e - log sqrt(2/pi))
///   half-normal:    log sigma + e^2 / (2 sigma^2)   (thesis eq. 3.12 halved; dropped:
///                                                    -log sqrt(2/pi))
/// @pre sigma > 0, e >= 0.
double negative_log_likelihood(ErrorDistribution d, double e, double sigma);

/// d/dsigma of negative_log_likelihood().
double d_negative_log_likelihood_d_sigma(ErrorDistribution d, double e, double sigma);

/// P(e <= k sigma):  Maxwell  erf(k/sqrt 2) - sqrt(2/pi) k exp(-k^2/2);
///                   half-normal  erf(k/sqrt 2).
double expected_fraction_within(ErrorDistribution d, double k);

/// A draw of e given sigma from three (Maxwell) or one (half-normal) standard normals z.
double error_from_normals(ErrorDistribution d, double sigma, const std::array<double, 3>& z);

/// "maxwell" / "half_normal", and back. @throws std::invalid_argument on an unknown name.
std::string to_string(ErrorDistribution d);
ErrorDistribution error_distribution_from_string(const std::string& name);

}  // namespace skyobs::error_model
