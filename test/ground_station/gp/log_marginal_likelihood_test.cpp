// SPDX-License-Identifier: MIT
#include "skyobs/gp/log_marginal_likelihood.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::flight_samples;
using testing::kAlgebra;
using testing::kNumeric;

// Eq. 1.4 the long way: dense K, an LU solve and an LU determinant.
double dense_log_marginal_likelihood(const Inputs& X, const Eigen::VectorXd& y,
                                     const Hyperparameters& h) {
  Eigen::MatrixXd K = SeArdKernel(h).matrix(X, X);
  K.diagonal().array() += h.sigma_n * h.sigma_n;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  const double n = static_cast<double>(y.size());
  return -0.5 * y.dot(lu.solve(y)) - 0.5 * std::log(lu.determinant()) -
         0.5 * n * std::log(2.0 * M_PI);
}

LogHyperparameters theta(double lx, double ly, double lz, double lt, double sf, double sn) {
  Hyperparameters h;
  h.length_scales << lx, ly, lz, lt;
  h.sigma_f = sf;
  h.sigma_n = sn;
  return h.to_log();
}

TEST(LogMarginalLikelihoodTest, EqualsDenseComputation) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(40, 11, &X, &y);
  LogMarginalLikelihood lml(X, y);
  for (const LogHyperparameters& log_theta :
       {theta(30, 40, 20, 15, 1.5, 0.3), theta(5, 80, 3, 100, 0.7, 0.05),
        theta(120, 120, 120, 2, 3.0, 1.0)}) {
    const double expected =
        dense_log_marginal_likelihood(X, y, Hyperparameters::from_log(log_theta));
    LogHyperparameters g;
    EXPECT_NEAR(lml.evaluate(log_theta, &g), expected, kAlgebra * std::abs(expected));
    EXPECT_NEAR(lml.evaluate(log_theta), expected, kAlgebra * std::abs(expected));
    EXPECT_EQ(lml.last_jitter(), 0.0);
  }
  EXPECT_EQ(lml.evaluations(), 6);
}

TEST(LogMarginalLikelihoodTest, GradientMatchesCentralDifferences) {
  Inputs X;
  Eigen::VectorXd y;
  // 150 samples: several levels of the recursive inverse (base blocks of 32).
  flight_samples(150, 12, &X, &y);
  LogMarginalLikelihood lml(X, y);
  for (const LogHyperparameters& log_theta :
       {theta(30, 40, 20, 15, 1.5, 0.3), theta(5, 80, 3, 100, 0.7, 0.05),
        theta(1.5, 2.0, 140, 40, 0.2, 0.4)}) {
    LogHyperparameters g;
    lml.evaluate(log_theta, &g);
    for (int i = 0; i < kNumHyperparameters; ++i) {
      constexpr double kStep = 1e-5;
      LogHyperparameters plus = log_theta;
      LogHyperparameters minus = log_theta;
      plus[i] += kStep;
      minus[i] -= kStep;
      const double numeric = (lml.evaluate(plus) - lml.evaluate(minus)) / (2.0 * kStep);
      EXPECT_NEAR(g[i], numeric, kNumeric * std::max(1.0, std::abs(numeric)))
          << "component " << i << " at theta = " << log_theta.transpose();
    }
  }
}

TEST(LogMarginalLikelihoodTest, DuplicateAndCollinearInputsGiveFiniteValues) {
  // 1 Hz along one straight line, every sample taken twice, with sigma_n at its lower bound
  // (K is ill-conditioned) and below it (K is singular in double precision).
  const int n = 60;
  Inputs X(n, kInputDim);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / 2;
    X.row(i) << 15.0 * t, 0.0, 800.0, t;
    y[i] = std::sin(0.05 * t);
  }
  LogMarginalLikelihood lml(X, y);
  for (const double sigma_n : {std::exp(-10.0), 1e-9}) {
    const LogHyperparameters log_theta = theta(148, 148, 148, 148, 2.0, sigma_n);
    LogHyperparameters g;
    const double value = lml.evaluate(log_theta, &g);
    EXPECT_TRUE(std::isfinite(value)) << sigma_n;
    EXPECT_TRUE(g.allFinite()) << sigma_n;
  }
  EXPECT_GT(lml.last_jitter(), 0.0);
}

TEST(LogMarginalLikelihoodTest, SubsampleIsTheLikelihoodOfEveryKthSample) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(10, 5, &X, &y);
  const LogMarginalLikelihood full(X, y);
  LogMarginalLikelihood every_third = full.subsample(3);  // samples 0, 3, 6, 9
  ASSERT_EQ(every_third.num_samples(), 4);
  Inputs Xs(4, kInputDim);
  Eigen::VectorXd ys(4);
  for (int i = 0; i < 4; ++i) {
    Xs.row(i) = X.row(3 * i);
    ys[i] = y[3 * i];
  }
  LogMarginalLikelihood direct(Xs, ys);
  const LogHyperparameters log_theta = theta(20.0, 30.0, 15.0, 40.0, 1.2, 0.3);
  LogHyperparameters g_sub;
  LogHyperparameters g_direct;
  EXPECT_EQ(every_third.evaluate(log_theta, &g_sub), direct.evaluate(log_theta, &g_direct));
  EXPECT_EQ(g_sub, g_direct);
  EXPECT_EQ(full.subsample(1).num_samples(), 10);
  EXPECT_EQ(full.subsample(20).num_samples(), 1);
  EXPECT_THROW(full.subsample(0), std::invalid_argument);
}

TEST(LogMarginalLikelihoodTest, EmptyTrainingSet) {
  LogMarginalLikelihood lml(Inputs(0, kInputDim), Eigen::VectorXd(0));
  LogHyperparameters g = LogHyperparameters::Ones();
  EXPECT_EQ(lml.evaluate(theta(10, 10, 10, 10, 1, 0.1), &g), 0.0);
  EXPECT_TRUE(g.isZero(0.0));
}

TEST(LogMarginalLikelihoodTest, RejectsBadInput) {
  Inputs X = Inputs::Zero(3, kInputDim);
  EXPECT_THROW(LogMarginalLikelihood(X, Eigen::VectorXd::Zero(2)), std::invalid_argument);
  X(1, 2) = std::nan("");
  EXPECT_THROW(LogMarginalLikelihood(X, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  LogMarginalLikelihood lml(Inputs::Zero(3, kInputDim), Eigen::VectorXd::Zero(3));
  LogHyperparameters theta = LogHyperparameters::Zero();
  theta[2] = INFINITY;
  EXPECT_THROW(lml.evaluate(theta), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
