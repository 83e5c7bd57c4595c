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
  Refactor();
}

void GaussianProcess::AddSample(const Input& x, double y) {
  if (!x.allFinite() || !std::isfinite(y)) {
    throw std::invalid_argument(
        "gp::GaussianProcess::AddSample: non-finite sample, expected "
        "finite (x, y, z, t) and value");
  }
  const Eigen::Index n = y_.size();
  X_.conservativeResize(n + 1, Eigen::NoChange);
  X_.row(n) = x.transpose();
  y_.conservativeResize(n + 1);
  y_[n] = y;
  Eigen::VectorXd a(n + 1);
  a.head(n) = kernel_.Column(X_.topRows(n), x);
  a[n] = kernel_.PriorVariance() + kernel_.NoiseVariance();
  if (!cholesky_.Append(a)) Refactor();
  UpdateAlpha();
}

void GaussianProcess::RemoveOldest(int count) {
  if (count < 0 || count > size()) {
    throw std::invalid_argument(
        "gp::GaussianProcess::RemoveOldest: count = " + std::to_string(count) +
        ", expected in [0, " + std::to_string(size()) + "]");
  }
  if (count == 0) return;
  const Eigen::Index m = size() - count;
  X_ = X_.bottomRows(m).eval();
  y_ = y_.tail(m).eval();
  cholesky_.RemoveLeading(count);
  UpdateAlpha();
}

void GaussianProcess::SetHyperparameters(const Hyperparameters& hyperparameters) {
  kernel_ = SeArdKernel(hyperparameters);
  Refactor();
}

OptimizerSummary GaussianProcess::OptimizeHyperparameters(const OptimizerOptions& options) {
  gp::LogMarginalLikelihood likelihood(X_, y_);
  const OptimizerSummary summary =
      HyperparameterOptimizer(options).Optimize(likelihood, hyperparameters());
  if (summary.IsSolutionUsable()) SetHyperparameters(summary.hyperparameters);
  return summary;
}

GaussianProcess::Prediction GaussianProcess::Predict(const Input& x) const {
  Prediction p;
  const double prior = kernel_.PriorVariance();
  if (size() == 0) {
    p.variance = prior;
    return p;
  }
  const Eigen::VectorXd k = kernel_.Column(X_, x);
  p.mean = k.dot(alpha_);
  p.variance = std::clamp(prior - cholesky_.SolveL(k).squaredNorm(), 0.0, prior);
  return p;
}

Eigen::MatrixXd GaussianProcess::ConditionalCovariance(const Inputs& X_new) const {
  Eigen::MatrixXd S = kernel_.Matrix(X_new, X_new);
  if (size() == 0) return S;
  Eigen::MatrixXd V = kernel_.Matrix(X_, X_new);  // n x m
  cholesky_.matrixL().triangularView<Eigen::Lower>().solveInPlace(V);
  S.selfadjointView<Eigen::Lower>().rankUpdate(V.transpose(), -1.0);
  return Eigen::MatrixXd(S.selfadjointView<Eigen::Lower>());
}

double GaussianProcess::LogMarginalLikelihood() const {
  const Eigen::VectorXd v = cholesky_.SolveL(y_);
  return -0.5 * v.squaredNorm() - 0.5 * cholesky_.LogDeterminant() -
         0.5 * static_cast<double>(size()) * kLog2Pi;
}

void GaussianProcess::Refactor() {
  Eigen::MatrixXd K = kernel_.Matrix(X_, X_);
  K.diagonal().array() += kernel_.NoiseVariance();
  cholesky_.Factor(K);
  UpdateAlpha();
}

void GaussianProcess::UpdateAlpha() {
  alpha_ = cholesky_.Solve(y_);
}

}  // namespace skyobs::gp
