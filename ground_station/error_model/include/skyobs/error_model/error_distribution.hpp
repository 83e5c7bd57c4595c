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
///
/// kStudentT (for the calibration on held-out areas): e = |d|, d ~ t_nu(0, sigma^2 I_3),
/// the 3-D Student t, i.e. d = z / sqrt(w / nu), z ~ N(0, sigma^2 I_3), w ~ chi2_nu: a
/// Gaussian error whose scale itself varies, from run to run, by an inverse-gamma factor.
/// On the crop dataset, once the model's sigma is fitted, the spread of e / sigma within one
/// run is near Maxwell, but the run's own scale (the realisation of its drift) varies between
/// runs and is not visible in the graph's features, so that over runs e / sigma has heavier
/// tails than Maxwell (more pairs within 1 sigma, fewer within 3; docs/results/slam_tuning.md).
/// Its nu (degrees of freedom, > 0; Maxwell as nu -> infinity) is fitted on data, see
/// Trainer; sigma is the scale of d (not its standard deviation, which is
/// sigma sqrt(nu / (nu - 2)) for nu > 2).
enum class ErrorDistribution {
  kMaxwell,     ///< e = |d|, d ~ N(0, sigma^2 I_3)
  kHalfNormal,  ///< e = |d|, d ~ N(0, sigma^2): the thesis, eq. 3.12
  kStudentT,    ///< e = |d|, d ~ t_nu(0, sigma^2 I_3)
};

/// Negative log density of e given sigma, up to a term that does not depend on sigma:
///   Maxwell:      3 log sigma + e^2 / (2 sigma^2)   (dropped: -2 log e - log sqrt(2/pi))
///   half-normal:    log sigma + e^2 / (2 sigma^2)   (thesis eq. 3.12 halved; dropped:
///                                                    -log sqrt(2/pi))
///   Student t:    3 log sigma + (nu + 3) / 2 log(1 + e^2 / (nu sigma^2))
///                 (dropped: the terms of e and nu alone, see log_density())
/// `dof` is nu, read by kStudentT only.
/// @pre sigma > 0, e >= 0; @throws std::invalid_argument for kStudentT with dof <= 0.
double negative_log_likelihood(ErrorDistribution d, double e, double sigma, double dof = 0.0);

/// d/dsigma of negative_log_likelihood().
double d_negative_log_likelihood_d_sigma(ErrorDistribution d, double e, double sigma,
                                         double dof = 0.0);

/// The full log density of e (every constant kept), to compare laws or values of nu:
///   Student t: log(4 pi e^2) + lgamma((nu + 3) / 2) - lgamma(nu / 2) - 3/2 log(nu pi)
///              - 3 log sigma - (nu + 3) / 2 log(1 + e^2 / (nu sigma^2)).
/// @pre e > 0 (the density of a norm vanishes at 0).
double log_density(ErrorDistribution d, double e, double sigma, double dof = 0.0);

/// P(e <= k sigma):  Maxwell  erf(k/sqrt 2) - sqrt(2/pi) k exp(-k^2/2);
///                   half-normal  erf(k/sqrt 2);
///                   Student t  I_x(3/2, nu/2), x = k^2 / (k^2 + nu) (e^2 / (3 sigma^2) is
///                   F(3, nu); I the regularised incomplete beta function).
double expected_fraction_within(ErrorDistribution d, double k, double dof = 0.0);

/// The regularised incomplete beta function I_x(a, b), x in [0, 1], a, b > 0 (continued
/// fraction, Lentz's method, to ~1e-14). @throws std::invalid_argument outside the domain.
double regularized_incomplete_beta(double a, double b, double x);

/// A draw of e given sigma from three (Maxwell) or one (half-normal) standard normals z.
/// @throws std::invalid_argument for kStudentT (it needs a chi-square draw as well).
double error_from_normals(ErrorDistribution d, double sigma, const std::array<double, 3>& z);

/// "maxwell" / "half_normal" / "student_t", and back. @throws std::invalid_argument on an unknown
/// name.
std::string to_string(ErrorDistribution d);
ErrorDistribution error_distribution_from_string(const std::string& name);

}  // namespace skyobs::error_model
