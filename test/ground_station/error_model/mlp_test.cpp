// SPDX-License-Identifier: MIT
#include "skyobs/error_model/mlp.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "gradient_check.hpp"

namespace skyobs::error_model {
namespace {

TEST(MlpTest, ParameterCountAndShapes) {
  const Mlp mlp({4, 7, 3, 2});
  EXPECT_EQ(mlp.num_parameters(), 4 * 7 + 7 + 7 * 3 + 3 + 3 * 2 + 2);
  Eigen::VectorXd theta(mlp.num_parameters());
  mlp.initialize(3, theta.data());
  const Eigen::MatrixXd y = mlp.forward(theta.data(), Eigen::MatrixXd::Ones(4, 5), nullptr);
  EXPECT_EQ(y.rows(), 2);
  EXPECT_EQ(y.cols(), 5);
  EXPECT_THROW(mlp.forward(theta.data(), Eigen::MatrixXd::Ones(3, 5), nullptr),
               std::invalid_argument);
  EXPECT_THROW(Mlp({4}), std::invalid_argument);
  EXPECT_THROW(Mlp({4, 0, 1}), std::invalid_argument);
}

TEST(MlpTest, HeInitialisationHasVarianceTwoOverFanIn) {
  const Mlp mlp({200, 300, 1});
  Eigen::VectorXd theta(mlp.num_parameters());
  mlp.initialize(11, theta.data());
  const Eigen::VectorXd w1 = theta.head(200 * 300);
  const double var = w1.squaredNorm() / w1.size() - std::pow(w1.mean(), 2);
  EXPECT_NEAR(var, 2.0 / 200.0, 0.02 * 2.0 / 200.0);
  EXPECT_EQ(theta.segment(200 * 300, 300).squaredNorm(), 0.0);  // zero biases
}

TEST(MlpTest, SameSeedSameBits) {
  const Mlp mlp({5, 6, 2});
  Eigen::VectorXd a(mlp.num_parameters()), b(mlp.num_parameters()), c(mlp.num_parameters());
  mlp.initialize(42, a.data());
  mlp.initialize(42, b.data());
  mlp.initialize(43, c.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// l = sum(V .* Y): dl/dY = V; check dl/dtheta and dl/dX against central differences.
TEST(MlpTest, BackwardMatchesCentralDifferences) {
  const Mlp mlp({3, 8, 5, 2});
  NormalSampler rng(5);
  Eigen::VectorXd theta(mlp.num_parameters());
  mlp.initialize(9, theta.data());
  for (int k = 0; k < theta.size(); ++k) theta(k) += 0.1 * rng();  // non-zero biases
  Eigen::MatrixXd x(3, 4), v(2, 4);
  for (int k = 0; k < x.size(); ++k) x(k) = rng();
  for (int k = 0; k < v.size(); ++k) v(k) = rng();
  Mlp::Cache cache;
  mlp.forward(theta.data(), x, &cache);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(theta.size());
  const Eigen::MatrixXd dx = mlp.backward(theta.data(), cache, v, grad.data());
  const auto loss_theta = [&](const Eigen::VectorXd& t) {
    return (v.array() * mlp.forward(t.data(), x, nullptr).array()).sum();
  };
  EXPECT_LT(testing_support::max_relative_error(loss_theta, theta, grad), kGradientTolerance);
  Eigen::VectorXd x_flat = Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
  const auto loss_x = [&](const Eigen::VectorXd& xf) {
    const Eigen::MatrixXd xm = Eigen::Map<const Eigen::MatrixXd>(xf.data(), 3, 4);
    return (v.array() * mlp.forward(theta.data(), xm, nullptr).array()).sum();
  };
  const Eigen::VectorXd dx_flat = Eigen::Map<const Eigen::VectorXd>(dx.data(), dx.size());
  EXPECT_LT(testing_support::max_relative_error(loss_x, x_flat, dx_flat), kGradientTolerance);
}

}  // namespace
}  // namespace skyobs::error_model
