// SPDX-License-Identifier: MIT
#include "skyobs/error_model/error_distribution.hpp"

#include <cmath>
#include <stdexcept>

namespace skyobs::error_model {
namespace {
constexpr double kSqrtTwoOverPi = 0.79788456080286535588;  // sqrt(2 / pi)
constexpr double kSqrtHalf = 0.70710678118654752440;       // 1 / sqrt(2)

double dimensions(ErrorDistribution d) {
  return d == ErrorDistribution::kMaxwell ? 3.0 : 1.0;
}
}  // namespace

double negative_log_likelihood(ErrorDistribution d, double e, double sigma) {
  const double u = e / sigma;
  return dimensions(d) * std::log(sigma) + 0.5 * u * u;
}

double d_negative_log_likelihood_d_sigma(ErrorDistribution d, double e, double sigma) {
  const double u = e / sigma;
  return (dimensions(d) - u * u) / sigma;
}

double expected_fraction_within(ErrorDistribution d, double k) {
  const double half_normal = std::erf(k * kSqrtHalf);
  if (d == ErrorDistribution::kHalfNormal) return half_normal;
  return half_normal - kSqrtTwoOverPi * k * std::exp(-0.5 * k * k);
}

double error_from_normals(ErrorDistribution d, double sigma, const std::array<double, 3>& z) {
  if (d == ErrorDistribution::kHalfNormal) return sigma * std::abs(z[0]);
  return sigma * std::sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
}

std::string to_string(ErrorDistribution d) {
  return d == ErrorDistribution::kMaxwell ? "maxwell" : "half_normal";
}

ErrorDistribution error_distribution_from_string(const std::string& name) {
  if (name == "maxwell") return ErrorDistribution::kMaxwell;
  if (name == "half_normal") return ErrorDistribution::kHalfNormal;
  throw std::invalid_argument("error distribution '" + name +
                              "', expected 'maxwell' or 'half_normal'");
}

}  // namespace skyobs::error_model
