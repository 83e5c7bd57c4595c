// SPDX-License-Identifier: MIT
#include "skyobs/gp/gaussian_process.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "skyobs/gp/log_marginal_likelihood.hpp"
#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::flight_samples;
using testing::kAlgebra;

Hyperparameters typical() {
  Hyperparameters h;
  h.length_scales << 60.0, 50.0, 25.0, 40.0;
  h.sigma_f = 1.2;
  h.sigma_n = 0.25;
  return h;
}

GaussianProcess build(const Inputs& X, const Eigen::VectorXd& y, const Hyperparameters& h) {
  GaussianProcess gp(h);
  for (Eigen::Index i = 0; i < X.rows(); ++i) gp.add_sample(X.row(i).transpose(), y[i]);
  return gp;
}

TEST(GaussianProcessTest, PredictionEqualsDenseFormula) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(50, 31, &X, &y);
  const Hyperparameters h = typical();
  const GaussianProcess gp = build(X, y, h);
  const SeArdKernel k(h);
  Eigen::MatrixXd K = k.matrix(X, X);
  K.diagonal().array() += h.sigma_n * h.sigma_n;
  const Eigen::MatrixXd K_inverse = K.inverse();
  for (const Input& x : {Input(10, 20, 805, 5), Input(-40, 30, 820, 20), Input(500, 0, 0, 0)}) {
    const Eigen::VectorXd ks = k.column(X, x);
    const GaussianProcess::Prediction p = gp.predict(x);
    EXPECT_NEAR(p.mean, ks.dot(K_inverse * y), kAlgebra);
    EXPECT_NEAR(p.variance, h.sigma_f * h.sigma_f - ks.dot(K_inverse * ks), kAlgebra);
  }
}

TEST(GaussianProcessTest, PosteriorVarianceBetweenZeroAndPrior) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(120, 32, &X, &y);
  Hyperparameters h = typical();
  h.sigma_n = std::exp(-10.0);  // nearly noise-free: variances at samples go to ~0
  const GaussianProcess gp = build(X, y, h);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> pick(0, 119);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double prior = h.sigma_f * h.sigma_f;
  for (int i = 0; i < 500; ++i) {
    // At, near and far from the samples.
    const Input x = X.row(pick(rng)).transpose() +
                    Input(normal(rng), normal(rng), normal(rng), normal(rng)) * (i % 3) * 20.0;
    const GaussianProcess::Prediction p = gp.predict(x);
    ASSERT_TRUE(std::isfinite(p.mean));
    ASSERT_GE(p.variance, 0.0);
    ASSERT_LE(p.variance, prior);
  }
  EXPECT_EQ(gp.predict(Input(1e5, 0, 0, 0)).variance, prior);
  EXPECT_EQ(GaussianProcess(h).predict(Input::Zero()).variance, prior);
}

TEST(GaussianProcessTest, RemoveOldestEqualsRebuild) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(60, 33, &X, &y);
  GaussianProcess gp = build(X, y, typical());
  gp.remove_oldest(25);
  const GaussianProcess rebuilt = build(X.bottomRows(35), y.tail(35), typical());
  ASSERT_EQ(gp.size(), 35);
  EXPECT_EQ(gp.inputs(), rebuilt.inputs());
  for (const Input& x : {Input(10, 20, 805, 30), Input(-40, 30, 820, 20)}) {
    EXPECT_NEAR(gp.predict(x).mean, rebuilt.predict(x).mean, kAlgebra);
    EXPECT_NEAR(gp.predict(x).variance, rebuilt.predict(x).variance, kAlgebra);
  }
  EXPECT_NEAR(gp.log_marginal_likelihood(), rebuilt.log_marginal_likelihood(), kAlgebra);
}

TEST(GaussianProcessTest, LikelihoodAgreesWithLikelihoodObject) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(70, 34, &X, &y);
  const GaussianProcess gp = build(X, y, typical());
  LogMarginalLikelihood lml(X, y);
  EXPECT_NEAR(gp.log_marginal_likelihood(), lml.evaluate(typical().to_log()), kAlgebra * 100);
}

TEST(GaussianProcessTest, DuplicateSamplesStayFiniteWithReportedJitter) {
  Hyperparameters h = typical();
  h.sigma_n = 1e-9;  // below the optimiser's bound: K is singular in double precision
  GaussianProcess gp(h);
  for (int i = 0; i < 30; ++i) {
    gp.add_sample(Input(15.0 * (i / 3), 0.0, 800.0, i / 3), 0.1 * (i / 3));  // each one 3 times
  }
  EXPECT_EQ(gp.size(), 30);
  EXPECT_GT(gp.jitter(), 0.0);
  const GaussianProcess::Prediction p = gp.predict(Input(20.0, 0.0, 800.0, 1.5));
  EXPECT_TRUE(std::isfinite(p.mean));
  EXPECT_TRUE(std::isfinite(p.variance));
  EXPECT_TRUE(std::isfinite(gp.log_marginal_likelihood()));
  EXPECT_NEAR(gp.predict(Input(30.0, 0.0, 800.0, 2.0)).mean, 0.2, 1e-3);
}

TEST(GaussianProcessTest, ConditionalCovarianceEqualsDenseFormula) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(40, 35, &X, &y);
  const Hyperparameters h = typical();
  const GaussianProcess gp = build(X, y, h);
  Inputs X_new(5, kInputDim);
  for (int i = 0; i < 5; ++i) X_new.row(i) << 15.0 * i, 5.0, 810.0, 10.0 + i;
  const SeArdKernel k(h);
  Eigen::MatrixXd K = k.matrix(X, X);
  K.diagonal().array() += h.sigma_n * h.sigma_n;
  const Eigen::MatrixXd expected =
      k.matrix(X_new, X_new) - k.matrix(X_new, X) * K.inverse() * k.matrix(X, X_new);
  const Eigen::MatrixXd S = gp.conditional_covariance(X_new);
  EXPECT_LT((S - expected).norm(), kAlgebra);
  EXPECT_EQ(S, S.transpose());
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(S(i, i), gp.predict(X_new.row(i).transpose()).variance, kAlgebra);
}

TEST(GaussianProcessTest, OptimizeAdoptsUsableHyperparameters) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(60, 36, &X, &y);
  GaussianProcess gp = build(X, y, Hyperparameters{});
  const double before = gp.log_marginal_likelihood();
  OptimizerOptions options;
  options.restarts = 1;
  const OptimizerSummary s = gp.optimize_hyperparameters(options);
  ASSERT_TRUE(s.is_solution_usable()) << s.brief_report();
  EXPECT_EQ(gp.hyperparameters().to_log(), s.hyperparameters.to_log());
  EXPECT_GT(gp.log_marginal_likelihood(), before);
  EXPECT_NEAR(gp.log_marginal_likelihood(), s.log_marginal_likelihood, 1e-8);
}

TEST(GaussianProcessTest, RejectsNonFiniteSamples) {
  GaussianProcess gp;
  EXPECT_THROW(gp.add_sample(Input(0, 0, std::nan(""), 0), 1.0), std::invalid_argument);
  EXPECT_THROW(gp.add_sample(Input::Zero(), INFINITY), std::invalid_argument);
  EXPECT_THROW(gp.remove_oldest(1), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
