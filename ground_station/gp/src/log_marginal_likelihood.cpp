// SPDX-License-Identifier: MIT
#include "skyobs/gp/log_marginal_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2 pi)
// Column panel width of the blocked triangular inverse and product (best of 32/64/128
// measured at n = 600).
constexpr Eigen::Index kPanel = 64;

}  // namespace

LogMarginalLikelihood::LogMarginalLikelihood(const Inputs& X, const Eigen::VectorXd& y) : y_(y) {
  if (X.rows() != y.size()) {
    throw std::invalid_argument("gp::LogMarginalLikelihood: " + std::to_string(X.rows()) +
                                " inputs and " + std::to_string(y.size()) +
                                " targets, expected as many of each");
  }
  if (!X.allFinite() || !y.allFinite()) {
    throw std::invalid_argument(
        "gp::LogMarginalLikelihood: non-finite training sample, expected "
        "finite inputs and targets");
  }
  const Eigen::Index n = y.size();
  for (int d = 0; d < kInputDim; ++d) {
    Eigen::MatrixXd& D = squared_differences_[d];
    D.resize(n, n);
    for (Eigen::Index j = 0; j < n; ++j) {
      D.col(j).tail(n - j) = (X.col(d).tail(n - j).array() - X(j, d)).square().matrix();
    }
  }
  K_.resize(n, n);
}

double LogMarginalLikelihood::Evaluate(const LogHyperparameters& log_theta,
                                       LogHyperparameters* gradient) {
  if (!log_theta.allFinite()) {
    throw std::invalid_argument(
        "gp::LogMarginalLikelihood::Evaluate: non-finite log "
        "hyperparameters, expected finite values");
  }
  ++evaluations_;
  const Eigen::Index n = y_.size();
  if (n == 0) {
    if (gradient != nullptr) gradient->setZero();
    return 0.0;
  }
  const Hyperparameters h = Hyperparameters::FromLog(log_theta);
  const double sf2 = h.sigma_f * h.sigma_f;
  const double sn2 = h.sigma_n * h.sigma_n;
  const Eigen::Array<double, kInputDim, 1> half_inv_l2 =
      0.5 * h.length_scales.array().square().inverse();

  // Lower triangle of K, column by column (column-major: the tails are contiguous).
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index m = n - j;
    auto col = K_.col(j).tail(m).array();
    col = squared_differences_[0].col(j).tail(m).array() * half_inv_l2[0];
    for (int d = 1; d < kInputDim; ++d) {
      col += squared_differences_[d].col(j).tail(m).array() * half_inv_l2[d];
    }
    col = (col > kMaxHalfSquaredDistance).select(0.0, sf2 * (-col).exp());
    K_(j, j) = sf2 + sn2;
  }
  cholesky_.Factor(K_);
  const Eigen::MatrixXd& L = cholesky_.matrixL();

  Eigen::VectorXd alpha = cholesky_.SolveL(y_);
  const double quadratic = alpha.squaredNorm();  // y^T K^-1 y = |L^-1 y|^2
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(alpha);
  const double value =
      -0.5 * quadratic - L.diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLog2Pi;

  if (gradient != nullptr) {
    InverseFromFactor();
    // Sums over the full symmetric matrices from their lower triangles: off-diagonal terms
    // count twice, D_d has a zero diagonal, K_f has sigma_f^2 on its diagonal.
    Eigen::Array<double, kInputDim, 1> g_length = Eigen::Array<double, kInputDim, 1>::Zero();
    double g_sf_offdiag = 0.0;
    double trace_w = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double w_jj = alpha[j] * alpha[j] - K_inverse_(j, j);
      trace_w += w_jj;
      const Eigen::Index m = n - j - 1;
      if (m == 0) continue;
      const Eigen::ArrayXd wk =
          (alpha[j] * alpha.tail(m).array() - K_inverse_.col(j).tail(m).array()) *
          K_.col(j).tail(m).array();
      g_sf_offdiag += wk.sum();
      for (int d = 0; d < kInputDim; ++d) {
        g_length[d] += (wk * squared_differences_[d].col(j).tail(m).array()).sum();
      }
    }
    // 1/2 * 2 (symmetry) * sum over the lower triangle * 2 half_inv_l2 = 2 sum * half_inv_l2.
    gradient->head<kInputDim>() = (2.0 * g_length * half_inv_l2).matrix();
    (*gradient)[kInputDim] = 2.0 * g_sf_offdiag + sf2 * trace_w;
    (*gradient)[kInputDim + 1] = sn2 * trace_w;
  }
  return value;
}

void LogMarginalLikelihood::InverseFromFactor() {
  // Blocked on column panels so that the work is in Eigen's triangular kernels:
  //   L^-1: panel j solves L[j:, j:] X = I[j:, panel] (rows above j are zero),
  //   K^-1 = L^-T L^-1: panel j of its lower triangle is (L^-1)[j:, j:]^T (L^-1)[j:, panel].
  // Each step is n^3/3 flops against n^3 for a dense solve against I.
  const Eigen::MatrixXd& L = cholesky_.matrixL();
  const Eigen::Index n = L.rows();
  L_inverse_.resize(n, n);
  K_inverse_.resize(n, n);
  for (Eigen::Index j = 0; j < n; j += kPanel) {
    const Eigen::Index w = std::min(kPanel, n - j);
    const Eigen::Index m = n - j;
    auto X = L_inverse_.block(j, j, m, w);
    X.topRows(w).setIdentity();
    X.bottomRows(m - w).setZero();
    L.bottomRightCorner(m, m).triangularView<Eigen::Lower>().solveInPlace(X);
  }
  for (Eigen::Index j = 0; j < n; j += kPanel) {
    const Eigen::Index w = std::min(kPanel, n - j);
    const Eigen::Index m = n - j;
    K_inverse_.block(j, j, m, w).noalias() =
        L_inverse_.bottomRightCorner(m, m).transpose().triangularView<Eigen::Upper>() *
        L_inverse_.block(j, j, m, w);
  }
}

}  // namespace skyobs::gp
