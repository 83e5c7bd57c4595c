// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/von_karman_gusts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace {

using skyobs::sim::gusts::von_karman_correlation;
using skyobs::sim::gusts::von_karman_spectrum;
using skyobs::sim::gusts::VonKarmanGusts;
using skyobs::sim::gusts::VonKarmanParams;

constexpr double kFeet = 0.3048;

// integral of fn over [a, b] on a log grid (trapezoids in log space).
template <typename F>
double log_integral(F fn, double a, double b, int n) {
  double sum = 0.0;
  const double la = std::log(a);
  const double lb = std::log(b);
  double prev_x = a;
  double prev_y = fn(a);
  for (int i = 1; i <= n; ++i) {
    const double x = std::exp(la + (lb - la) * i / n);
    const double y = fn(x);
    sum += 0.5 * (y + prev_y) * (x - prev_x);
    prev_x = x;
    prev_y = y;
  }
  return sum;
}

TEST(VonKarmanTest, LowAltitudeParametersOfMilF8785C) {
  const VonKarmanParams p = VonKarmanParams::low_altitude(150.0, 7.7);  // light, 15 kt
  const double h = 150.0 / kFeet;
  const double q = 0.177 + 0.000823 * h;
  EXPECT_NEAR(p.length[2], 150.0, 1e-9);
  EXPECT_NEAR(p.length[0], h / std::pow(q, 1.2) * kFeet, 1e-9);
  EXPECT_NEAR(p.length[0], 287.0, 1.0);
  EXPECT_NEAR(p.sigma[2], 0.77, 1e-12);
  EXPECT_NEAR(p.sigma[0], 0.77 / std::pow(q, 0.4), 1e-12);
  EXPECT_EQ(p.sigma[0], p.sigma[1]);
  EXPECT_THROW(VonKarmanParams::low_altitude(400.0, 7.7), std::invalid_argument);
  EXPECT_THROW(VonKarmanParams::low_altitude(150.0, -1.0), std::invalid_argument);
}

TEST(VonKarmanTest, SpectraIntegrateToTheVariance) {
  VonKarmanParams p;
  p.sigma = {1.3, 0.9, 0.7};
  p.length = {290.0, 200.0, 150.0};
  for (int c = 0; c < 3; ++c) {
    const double var =
        log_integral([&](double w) { return von_karman_spectrum(p, c, w); }, 1e-9, 1e7, 200000);
    EXPECT_NEAR(var / (p.sigma[c] * p.sigma[c]), 1.0, 2e-3) << "component " << c;
  }
}

TEST(VonKarmanTest, CorrelationsIntegrateToTheScaleLengths) {
  VonKarmanParams p;
  p.length = {300.0, 300.0, 150.0};
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(von_karman_correlation(p, c, 0.0), 1.0, 1e-6);
    const double integral =
        log_integral([&](double xi) { return von_karman_correlation(p, c, xi); }, 1e-6,
                     60.0 * p.length[c], 100000);
    const double expected = c == 0 ? p.length[c] : 0.5 * p.length[c];  // pi/2 Phi(0) / sigma^2
    EXPECT_NEAR(integral / expected, 1.0, 0.01) << "component " << c;
  }
}

TEST(VonKarmanGustsTest, SeriesHaveTheModelVarianceAndCorrelation) {
  const VonKarmanParams p = VonKarmanParams::low_altitude(150.0, 15.4);  // moderate, 30 kt
  constexpr int kSeeds = 6;
  const double lags[] = {0.25, 0.5, 1.0, 2.0};  // [L]
  for (int c = 0; c < 3; ++c) {
    double var = 0.0;
    double corr[4] = {0, 0, 0, 0};
    for (int s = 0; s < kSeeds; ++s) {
      const VonKarmanGusts g(p, 1000 + s);
      const std::vector<double>& x = g.samples(c);
      const int n = static_cast<int>(x.size());
      double v = 0.0;
      for (const double xi : x) v += xi * xi;
      v /= n;
      var += v / kSeeds;
      for (int l = 0; l < 4; ++l) {
        const int m = static_cast<int>(std::lround(lags[l] * p.length[c]));  // spacing 1 m
        double r = 0.0;
        for (int j = 0; j < n; ++j) r += x[j] * x[(j + m) % n];
        corr[l] += r / n / v / kSeeds;
      }
    }
    EXPECT_NEAR(std::sqrt(var) / p.sigma[c], 1.0, 0.05) << "component " << c;
    for (int l = 0; l < 4; ++l) {
      EXPECT_NEAR(corr[l], von_karman_correlation(p, c, lags[l] * p.length[c]), 0.05)
          << "component " << c << " lag " << lags[l] << " L";
    }
  }
}

TEST(VonKarmanGustsTest, SeededDeterministicPeriodicAndRotatedToEnu) {
  VonKarmanParams p;
  const VonKarmanGusts a(p, 5, 1.0, 4096);
  const VonKarmanGusts b(p, 5, 1.0, 4096);
  const VonKarmanGusts c(p, 6, 1.0, 4096);
  EXPECT_EQ(a.at(123.4), b.at(123.4));
  EXPECT_NE(a.at(123.4), c.at(123.4));
  EXPECT_TRUE(a.at(10.25).isApprox(a.at(10.25 + a.period()), 1e-9));
  // Linear interpolation between samples.
  EXPECT_NEAR(a.at(10.25).x(), 0.75 * a.samples(0)[10] + 0.25 * a.samples(0)[11], 1e-12);
  const double psi = 0.7;
  const Eigen::Vector3d g = a.at(50.0);
  const Eigen::Vector3d gw = a.at_W(50.0, psi);
  EXPECT_NEAR(gw.x(), std::cos(psi) * g.x() - std::sin(psi) * g.y(), 1e-12);
  EXPECT_NEAR(gw.y(), std::sin(psi) * g.x() + std::cos(psi) * g.y(), 1e-12);
  EXPECT_EQ(gw.z(), g.z());
}

TEST(VonKarmanGustsTest, RejectsBadParameters) {
  VonKarmanParams p;
  EXPECT_THROW(VonKarmanGusts(p, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(VonKarmanGusts(p, 1, 1.0, 1000), std::invalid_argument);
  p.length[1] = 0.0;
  EXPECT_THROW(VonKarmanGusts(p, 1), std::invalid_argument);
}

}  // namespace
