// SPDX-License-Identifier: MIT
#include "skyobs/gp/sample_retention.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp {
namespace {

TEST(SampleRetentionTest, MinimumAgeWinsForShortTimeLengthScales) {
  const SampleRetention retention;  // h_tol = 0.1, min_age = 60 s
  EXPECT_EQ(retention.max_age(1.0), 60.0);
  EXPECT_EQ(retention.max_age(20.0), 60.0);  // 20 sqrt(2 ln 10) = 42.9 s < 60 s
}

TEST(SampleRetentionTest, CorrelationAtMaxAgeIsTheTolerance) {
  const SampleRetention retention;
  const double l_t = 100.0;
  const double age = retention.max_age(l_t);
  EXPECT_NEAR(age, 100.0 * std::sqrt(2.0 * std::log(10.0)), 1e-9);
  // The kernel with spatial coordinates zeroed and sigma_f = 1 is the correlation rho.
  Hyperparameters h;
  h.length_scales << 10.0, 10.0, 10.0, l_t;
  h.sigma_f = 1.0;
  const SeArdKernel k(h);
  EXPECT_NEAR(k(Input(0, 0, 0, age), Input(0, 0, 0, 0)), 0.1, 1e-12);
}

TEST(SampleRetentionTest, CountsExpiredLeadingSamples) {
  const SampleRetention retention;
  const double l_t = 50.0;  // max age 107.30 s
  Eigen::VectorXd times(6);
  times << 0.0, 10.0, 12.0, 12.7, 13.0, 120.0;
  EXPECT_EQ(retention.count_expired(times, 120.0, l_t), 4);  // 120 - 12.7 = 107.3 > 107.298
  EXPECT_EQ(retention.count_expired(times, 120.2, l_t), 4);  // 120.2 - 13 = 107.2 stays
  EXPECT_EQ(retention.count_expired(times, 120.3, l_t), 5);  // 120.3 - 13 = 107.3 goes
  EXPECT_EQ(retention.count_expired(times, 100.0, l_t), 0);
  EXPECT_EQ(retention.count_expired(times, 1000.0, l_t), 6);
  EXPECT_EQ(retention.count_expired(Eigen::VectorXd(0), 10.0, l_t), 0);
  // Short l_t: only the 60 s floor applies, a sample exactly 60 s old stays.
  Eigen::VectorXd t2(3);
  t2 << 0.0, 0.5, 60.0;
  EXPECT_EQ(retention.count_expired(t2, 60.0, 1.0), 0);
  EXPECT_EQ(retention.count_expired(t2, 60.25, 1.0), 1);
}

TEST(SampleRetentionTest, RejectsBadOptions) {
  SampleRetention::Options o;
  o.h_tol = 1.0;
  EXPECT_THROW(SampleRetention{o}, std::invalid_argument);
  o.h_tol = 0.1;
  o.min_age = -1.0;
  EXPECT_THROW(SampleRetention{o}, std::invalid_argument);
  EXPECT_THROW(SampleRetention().max_age(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
