// SPDX-License-Identifier: MIT
#include "skyobs/error_model/error_distribution.hpp"

#include <cmath>
#include <stdexcept>
#include "skyobs/math/constants.hpp"

namespace skyobs::error_model {
namespace {
constexpr double kSqrtTwoOverPi = 0.79788456080286535588;  // sqrt(2 / pi)
constexpr double kSqrtHalf = 0.70710678118654752440;       // 1 / sqrt(2)

using skyobs::math::kPi;

double dimensions(ErrorDistribution d) {
  return d == ErrorDistribution::kHalfNormal ? 1.0 : 3.0;
}

double checked_dof(double dof) {
  if (!(dof > 0.0) || !std::isfinite(dof)) {
    throw std::invalid_argument("student_t error distribution: dof (nu) " + std::to_string(dof) +
                                ", expected finite and > 0");
  }
  return dof;
}

// Continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-15;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    // Even step: d_2m = m (b - m) x / ((a + 2m - 1)(a + 2m)).
    double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + num * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + num / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    // Odd step: d_2m+1 = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + num * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + num / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return h;
}
}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0 && b > 0.0 && x >= 0.0 && x <= 1.0)) {
    throw std::invalid_argument("regularized_incomplete_beta: a " + std::to_string(a) + ", b " +
                                std::to_string(b) + ", x " + std::to_string(x) +
                                ", expected a > 0, b > 0, x in [0, 1]");
  }
  if (x == 0.0 || x == 1.0) return x;
  // x^a (1 - x)^b / (a B(a, b)), then the continued fraction on the side where it converges.
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double negative_log_likelihood(ErrorDistribution d, double e, double sigma, double dof) {
  const double u = e / sigma;
  if (d == ErrorDistribution::kStudentT) {
    const double nu = checked_dof(dof);
    return 3.0 * std::log(sigma) + 0.5 * (nu + 3.0) * std::log1p(u * u / nu);
  }
  return dimensions(d) * std::log(sigma) + 0.5 * u * u;
}

double d_negative_log_likelihood_d_sigma(ErrorDistribution d, double e, double sigma, double dof) {
  const double u = e / sigma;
  if (d == ErrorDistribution::kStudentT) {
    const double nu = checked_dof(dof);
    // d/dsigma [(nu + 3)/2 log(1 + u^2/nu)] = -(nu + 3) u^2 / (sigma (nu + u^2))
    return (3.0 - (nu + 3.0) * u * u / (nu + u * u)) / sigma;
  }
  return (dimensions(d) - u * u) / sigma;
}

double log_density(ErrorDistribution d, double e, double sigma, double dof) {
  const double u = e / sigma;
  switch (d) {
    case ErrorDistribution::kMaxwell:
      return std::log(kSqrtTwoOverPi) + 2.0 * std::log(u) - 0.5 * u * u - std::log(sigma);
    case ErrorDistribution::kHalfNormal:
      return std::log(kSqrtTwoOverPi) - 0.5 * u * u - std::log(sigma);
    case ErrorDistribution::kStudentT: {
      const double nu = checked_dof(dof);
      return std::log(4.0 * kPi * e * e) + std::lgamma(0.5 * (nu + 3.0)) - std::lgamma(0.5 * nu) -
             1.5 * std::log(nu * kPi) - 3.0 * std::log(sigma) -
             0.5 * (nu + 3.0) * std::log1p(u * u / nu);
    }
  }
  return 0.0;
}

double expected_fraction_within(ErrorDistribution d, double k, double dof) {
  if (d == ErrorDistribution::kStudentT) {
    const double nu = checked_dof(dof);
    return regularized_incomplete_beta(1.5, 0.5 * nu, k * k / (k * k + nu));
  }
  const double half_normal = std::erf(k * kSqrtHalf);
  if (d == ErrorDistribution::kHalfNormal) return half_normal;
  return half_normal - kSqrtTwoOverPi * k * std::exp(-0.5 * k * k);
}

double error_from_normals(ErrorDistribution d, double sigma, const std::array<double, 3>& z) {
  if (d == ErrorDistribution::kStudentT) {
    throw std::invalid_argument(
        "error_from_normals: student_t needs a chi-square draw besides three normals");
  }
  if (d == ErrorDistribution::kHalfNormal) return sigma * std::abs(z[0]);
  return sigma * std::sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
}

std::string to_string(ErrorDistribution d) {
  switch (d) {
    case ErrorDistribution::kMaxwell:
      return "maxwell";
    case ErrorDistribution::kHalfNormal:
      return "half_normal";
    case ErrorDistribution::kStudentT:
      return "student_t";
  }
  return "";
}

ErrorDistribution error_distribution_from_string(const std::string& name) {
  if (name == "maxwell") return ErrorDistribution::kMaxwell;
  if (name == "half_normal") return ErrorDistribution::kHalfNormal;
  if (name == "student_t") return ErrorDistribution::kStudentT;
  throw std::invalid_argument("error distribution '" + name +
                              "', expected 'maxwell', 'half_normal' or 'student_t'");
}

}  // namespace skyobs::error_model
