// SPDX-License-Identifier: MIT
#include "skyobs/error_model/error_distribution.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "skyobs/error_model/mlp.hpp"

namespace skyobs::error_model {
namespace {

TEST(ErrorDistributionTest, ExpectedFractionsHalfNormalAreTheThesisTable) {
  // thesis fig. 3.22, "expected fraction" column.
  const ErrorDistribution d = ErrorDistribution::kHalfNormal;
  EXPECT_NEAR(expected_fraction_within(d, 1), 0.6827, 1e-4);
  EXPECT_NEAR(expected_fraction_within(d, 2), 0.9545, 1e-4);
  EXPECT_NEAR(expected_fraction_within(d, 3), 0.9973, 1e-4);
  EXPECT_NEAR(expected_fraction_within(d, 4), 0.99993, 1e-5);
}

TEST(ErrorDistributionTest, ExpectedFractionsMatchMonteCarlo) {
  NormalSampler rng(21);
  const int n = 200000;
  for (ErrorDistribution d : {ErrorDistribution::kMaxwell, ErrorDistribution::kHalfNormal}) {
    int within[3] = {0, 0, 0};
    for (int s = 0; s < n; ++s) {
      const double e = error_from_normals(d, 2.0, {rng(), rng(), rng()});
      for (int k = 1; k <= 3; ++k) within[k - 1] += e <= 2.0 * k;
    }
    for (int k = 1; k <= 3; ++k) {
      // binomial standard error <= 0.0012 at n = 2e5: 5 of them.
      EXPECT_NEAR(within[k - 1] / static_cast<double>(n), expected_fraction_within(d, k), 0.006)
          << to_string(d) << " k = " << k;
    }
  }
  // Maxwell: 0.199, 0.739, 0.971 within 1, 2, 3 sigma.
  EXPECT_NEAR(expected_fraction_within(ErrorDistribution::kMaxwell, 1), 0.1987, 1e-4);
  EXPECT_NEAR(expected_fraction_within(ErrorDistribution::kMaxwell, 2), 0.7385, 1e-4);
}

TEST(ErrorDistributionTest, NllDerivativeAndMinimum) {
  for (ErrorDistribution d : {ErrorDistribution::kMaxwell, ErrorDistribution::kHalfNormal}) {
    const double e = 1.7;
    const double sigma = 0.9;
    const double h = 1e-6;
    const double fd =
        (negative_log_likelihood(d, e, sigma + h) - negative_log_likelihood(d, e, sigma - h)) /
        (2 * h);
    EXPECT_NEAR(d_negative_log_likelihood_d_sigma(d, e, sigma), fd, 1e-8);
    // Minimum at sigma = e / sqrt(dim).
    const double dim = d == ErrorDistribution::kMaxwell ? 3.0 : 1.0;
    EXPECT_NEAR(d_negative_log_likelihood_d_sigma(d, e, e / std::sqrt(dim)), 0.0, 1e-12);
  }
  EXPECT_EQ(error_distribution_from_string("maxwell"), ErrorDistribution::kMaxwell);
  EXPECT_EQ(error_distribution_from_string(to_string(ErrorDistribution::kHalfNormal)),
            ErrorDistribution::kHalfNormal);
  EXPECT_THROW(error_distribution_from_string("gauss"), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::error_model
