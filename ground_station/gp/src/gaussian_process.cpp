// SPDX-License-Identifier: MIT
#include "skyobs/gp/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/gp/log_marginal_likelihood.hpp"

namespace skyobs::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2 pi)

}  // namespace

GaussianProcess::GaussianProcess(const Hyperparameters& hyperparameters)
    : kernel_(hyperparameters), X_(0, kInputDim) {
  refactor();
}

void GaussianProcess::add_sample(const Input& x, double y) {
  if (!x.allFinite() || !std::isfinite(y)) {
    throw std::invalid_argument(
        "gp::GaussianProcess::add_sample: non-finite sample, expected "
        "finite (x, y, z, t) and value");
  }
  const Eigen::Index n = y_.size();
  X_.conservativeResize(n + 1, Eigen::NoChange);
  X_.row(n) = x.transpose();
  y_.conservativeResize(n + 1);
  y_[n] = y;
  Eigen::VectorXd a(n + 1);
  a.head(n) = kernel_.column(X_.topRows(n), x);
  a[n] = kernel_.prior_variance() + kernel_.noise_variance();
  if (!cholesky_.append(a)) refactor();
  update_alpha();
}

void GaussianProcess::remove_oldest(int count) {
  if (count < 0 || count > size()) {
    throw std::invalid_argument(
        "gp::GaussianProcess::remove_oldest: count = " + std::to_string(count) +
        ", expected in [0, " + std::to_string(size()) + "]");
  }
  if (count == 0) return;
  const Eigen::Index m = size() - count;
  X_ = X_.bottomRows(m).eval();
  y_ = y_.tail(m).eval();
  cholesky_.remove_leading(count);
  update_alpha();
}

void GaussianProcess::set_hyperparameters(const Hyperparameters& hyperparameters) {
  kernel_ = SeArdKernel(hyperparameters);
  refactor();
}

OptimizerSummary GaussianProcess::optimize_hyperparameters(const OptimizerOptions& options) {
  gp::LogMarginalLikelihood likelihood(X_, y_);
  const OptimizerSummary summary =
      HyperparameterOptimizer(options).optimize(likelihood, hyperparameters());
  if (summary.is_solution_usable()) set_hyperparameters(summary.hyperparameters);
  return summary;
}

GaussianProcess::Prediction GaussianProcess::predict(const Input& x) const {
  Prediction p;
  const double prior = kernel_.prior_variance();
  if (size() == 0) {
    p.variance = prior;
    return p;
  }
  const Eigen::VectorXd k = kernel_.column(X_, x);
  p.mean = k.dot(alpha_);
  p.variance = std::clamp(prior - cholesky_.solve_l(k).squaredNorm(), 0.0, prior);
  return p;
}

Eigen::MatrixXd GaussianProcess::conditional_covariance(const Inputs& X_new) const {
  Eigen::MatrixXd S = kernel_.matrix(X_new, X_new);
  if (size() == 0) return S;
  Eigen::MatrixXd V = kernel_.matrix(X_, X_new);  // n x m
  cholesky_.matrixL().triangularView<Eigen::Lower>().solveInPlace(V);
  S.selfadjointView<Eigen::Lower>().rankUpdate(V.transpose(), -1.0);
  return Eigen::MatrixXd(S.selfadjointView<Eigen::Lower>());
}

double GaussianProcess::log_marginal_likelihood() const {
  const Eigen::VectorXd v = cholesky_.solve_l(y_);
  return -0.5 * v.squaredNorm() - 0.5 * cholesky_.log_determinant() -
         0.5 * static_cast<double>(size()) * kLog2Pi;
}

void GaussianProcess::refactor() {
  Eigen::MatrixXd K = kernel_.matrix(X_, X_);
  K.diagonal().array() += kernel_.noise_variance();
  cholesky_.factor(K);
  update_alpha();
}

void GaussianProcess::update_alpha() {
  alpha_ = cholesky_.solve(y_);
}

}  // namespace skyobs::gp
