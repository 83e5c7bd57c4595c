// SPDX-License-Identifier: MIT
#include "skyobs/sim/sensors/gauss_markov.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace skyobs::sim {
namespace {

TEST(GaussMarkovTest, StationaryStdAndCorrelationMatchTheirParameters) {
  const double sigma = 2.0, tau = 10.0, dt = 0.5;
  GaussMarkov b(sigma, tau);
  Rng rng(6);
  std::vector<double> x;
  for (int i = 0; i < 200000; ++i) x.push_back(b.sample(i * dt, rng));
  double mean = 0, var = 0, lag1 = 0, lag20 = 0;
  for (const double v : x) mean += v / x.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    var += (x[i] - mean) * (x[i] - mean) / x.size();
    if (i + 1 < x.size()) lag1 += (x[i] - mean) * (x[i + 1] - mean) / (x.size() - 1);
    if (i + 20 < x.size()) lag20 += (x[i] - mean) * (x[i + 20] - mean) / (x.size() - 20);
  }
  EXPECT_NEAR(std::sqrt(var), sigma, 0.05 * sigma);
  EXPECT_NEAR(lag1 / var, std::exp(-dt / tau), 0.01);
  EXPECT_NEAR(lag20 / var, std::exp(-20 * dt / tau), 0.05);
  EXPECT_NEAR(mean, 0.0, 0.15);
}

TEST(GaussMarkovTest, ZeroSigmaStaysZero) {
  GaussMarkov b(0.0, 5.0);
  Rng rng(1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(b.sample(i, rng), 0.0);
}

TEST(SampleClockTest, TimeMustIncreaseStrictly) {
  SampleClock c("gps");
  c.advance(0.0);
  c.advance(0.1);
  EXPECT_THROW(c.advance(0.1), std::invalid_argument);
  EXPECT_THROW(c.advance(0.05), std::invalid_argument);
  EXPECT_THROW(c.advance(std::nan("")), std::invalid_argument);
  c.advance(0.2);
}

}  // namespace
}  // namespace skyobs::sim
