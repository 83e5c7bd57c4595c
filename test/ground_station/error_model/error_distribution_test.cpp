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

// The 3-D Student t (the law of the run-to-run scale of the crop dataset's errors): its
// expected fractions against scipy.stats.f.cdf(k^2 / 3, 3, nu) (e^2 / (3 sigma^2) ~ F(3, nu)),
// and against a Monte Carlo of z / sqrt(w / nu).
TEST(ErrorDistributionTest, StudentTExpectedFractions) {
  const ErrorDistribution t = ErrorDistribution::kStudentT;
  // scipy 1.10: stats.f.cdf(k * k / 3, 3, nu) for k = 1, 2, 3, 6.
  const double nu3[4] = {0.195501109477885, 0.590635388785585, 0.804498890522115, 0.96462887585698};
  const double nu5[4] = {0.197422937648916, 0.637699279865276, 0.8661452793012, 0.989892083228757};
  const double nu30[4] = {0.19870469992821, 0.717965854848225, 0.953935659457789,
                          0.999975221588223};
  const int ks[4] = {1, 2, 3, 6};
  for (int q = 0; q < 4; ++q) {
    EXPECT_NEAR(expected_fraction_within(t, ks[q], 3.0), nu3[q], 1e-12);
    EXPECT_NEAR(expected_fraction_within(t, ks[q], 5.0), nu5[q], 1e-12);
    EXPECT_NEAR(expected_fraction_within(t, ks[q], 30.0), nu30[q], 1e-12);
  }
  // Maxwell is the limit nu -> infinity.
  for (int k = 1; k <= 6; ++k) {
    EXPECT_NEAR(expected_fraction_within(t, k, 1e7),
                expected_fraction_within(ErrorDistribution::kMaxwell, k), 1e-6);
  }
  NormalSampler rng(23);
  const int n = 200000;
  int within[3] = {0, 0, 0};
  for (int s = 0; s < n; ++s) {
    double w = 0.0;
    for (int q = 0; q < 5; ++q) {
      const double x = rng();
      w += x * x;
    }
    const double e = 2.0 * std::sqrt(5.0 / w) *
                     error_from_normals(ErrorDistribution::kMaxwell, 1.0, {rng(), rng(), rng()});
    for (int k = 1; k <= 3; ++k) within[k - 1] += e <= 2.0 * k;
  }
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(within[k - 1] / static_cast<double>(n), expected_fraction_within(t, k, 5.0), 0.006);
  }
  EXPECT_THROW(expected_fraction_within(t, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(negative_log_likelihood(t, 1.0, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(error_from_normals(t, 1.0, {0.1, 0.2, 0.3}), std::invalid_argument);
  EXPECT_THROW(regularized_incomplete_beta(1.5, 2.0, 1.5), std::invalid_argument);
  EXPECT_EQ(error_distribution_from_string(to_string(t)), t);
}

TEST(ErrorDistributionTest, StudentTNllDerivativeAndDensity) {
  const ErrorDistribution t = ErrorDistribution::kStudentT;
  for (double nu : {2.0, 5.0, 40.0}) {
    const double e = 1.7, sigma = 0.9, h = 1e-6;
    const double fd = (negative_log_likelihood(t, e, sigma + h, nu) -
                       negative_log_likelihood(t, e, sigma - h, nu)) /
                      (2 * h);
    EXPECT_NEAR(d_negative_log_likelihood_d_sigma(t, e, sigma, nu), fd, 1e-8) << nu;
    // The NLL and the full log density differ by a term free of sigma.
    const double c1 = negative_log_likelihood(t, e, sigma, nu) + log_density(t, e, sigma, nu);
    const double c2 = negative_log_likelihood(t, e, 2.5, nu) + log_density(t, e, 2.5, nu);
    EXPECT_NEAR(c1, c2, 1e-12);
  }
  // scipy: stats.f.logpdf(t, 3, 5) + log(2 e / (3 sigma^2)), t = e^2 / (3 sigma^2).
  EXPECT_NEAR(log_density(t, 1.1, 0.7, 5.0), -0.438006151702535, 1e-12);
  // The densities integrate to 1 (midpoint rule on [0, 60 sigma]; the t tail beyond is ~1e-7).
  for (ErrorDistribution d : {ErrorDistribution::kMaxwell, ErrorDistribution::kHalfNormal,
                              ErrorDistribution::kStudentT}) {
    double sum = 0.0;
    const double step = 1e-3;
    for (int q = 0; q < 60000; ++q)
      sum += std::exp(log_density(d, (q + 0.5) * step, 1.0, 5.0)) * step;
    EXPECT_NEAR(sum, 1.0, 1e-5) << to_string(d);
  }
}

}  // namespace
}  // namespace skyobs::error_model
