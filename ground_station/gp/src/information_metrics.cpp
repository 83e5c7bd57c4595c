// SPDX-License-Identifier: MIT
#include "skyobs/gp/information_metrics.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

#include "skyobs/gp/robust_cholesky.hpp"

namespace skyobs::gp {
namespace {

RobustCholesky factor_measurement_covariance(const Eigen::MatrixXd& S, double sigma_n,
                                             const char* where) {
  if (S.rows() != S.cols() || !(sigma_n > 0.0)) {
    throw std::invalid_argument(std::string("gp::") + where + ": covariance " +
                                std::to_string(S.rows()) + " x " + std::to_string(S.cols()) +
                                ", sigma_n = " + std::to_string(sigma_n) +
                                ", expected a square matrix and sigma_n > 0");
  }
  Eigen::MatrixXd A = S;
  A.diagonal().array() += sigma_n * sigma_n;
  RobustCholesky cholesky;
  cholesky.factor(A);
  return cholesky;
}

}  // namespace

double t_optimality(const Eigen::MatrixXd& conditional_covariance, double sigma_n) {
  const RobustCholesky c =
      factor_measurement_covariance(conditional_covariance, sigma_n, "TOptimality");
  // tr(A^-1) = tr(L^-T L^-1) = |L^-1|_F^2.
  Eigen::MatrixXd L_inverse = Eigen::MatrixXd::Identity(c.size(), c.size());
  c.matrixL().triangularView<Eigen::Lower>().solveInPlace(L_inverse);
  return L_inverse.squaredNorm();
}

double d_optimality(const Eigen::MatrixXd& conditional_covariance, double sigma_n) {
  return -factor_measurement_covariance(conditional_covariance, sigma_n, "DOptimality")
              .log_determinant();
}

}  // namespace skyobs::gp
