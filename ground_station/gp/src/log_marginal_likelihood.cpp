// SPDX-License-Identifier: MIT
#include "skyobs/gp/log_marginal_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/gp/cholesky_inverse.hpp"

namespace skyobs::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2 pi)

}  // namespace

LogMarginalLikelihood::LogMarginalLikelihood(const Inputs& X, const Eigen::VectorXd& y)
    : X_(X), y_(y) {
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
  K_.resize(n, n);
  alpha_.resize(n);
  K_inverse_.resize(n, n);
  inverse_workspace_.resize(n - n / 2, n / 2);
  gradient_terms_.resize(n);
}

LogMarginalLikelihood LogMarginalLikelihood::subsample(int stride) const {
  if (stride < 1) {
    throw std::invalid_argument("gp::LogMarginalLikelihood::subsample: stride = " +
                                std::to_string(stride) + ", expected >= 1");
  }
  const Eigen::Index n = y_.size();
  const Eigen::Index m = (n + stride - 1) / stride;
  Inputs X(m, kInputDim);
  Eigen::VectorXd y(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    X.row(i) = X_.row(i * stride);
    y[i] = y_[i * stride];
  }
  return LogMarginalLikelihood(X, y);
}

double LogMarginalLikelihood::evaluate(const LogHyperparameters& log_theta,
                                       LogHyperparameters* gradient) {
  if (!log_theta.allFinite()) {
    throw std::invalid_argument(
        "gp::LogMarginalLikelihood::evaluate: non-finite log "
        "hyperparameters, expected finite values");
  }
  ++evaluations_;
  const Eigen::Index n = y_.size();
  if (n == 0) {
    if (gradient != nullptr) gradient->setZero();
    return 0.0;
  }
  const Hyperparameters h = Hyperparameters::from_log(log_theta);
  const double sf2 = h.sigma_f * h.sigma_f;
  const double sn2 = h.sigma_n * h.sigma_n;
  const Eigen::Array<double, kInputDim, 1> half_inv_l2 =
      0.5 * h.length_scales.array().square().inverse();

  // Lower triangle of K, column by column (column-major: the tails are contiguous). D_d,ij
  // is recomputed from the inputs at each pass: two flops per entry, against 8 bytes
  // fetched per entry from a stored D_d (n^2 / 2 of them, beyond the caches at n = 600).
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index m = n - j;
    auto col = K_.col(j).tail(m).array();
    col = (X_.col(0).tail(m).array() - X_(j, 0)).square() * half_inv_l2[0];
    for (int d = 1; d < kInputDim; ++d) {
      col += (X_.col(d).tail(m).array() - X_(j, d)).square() * half_inv_l2[d];
    }
    col = (col > kMaxHalfSquaredDistance).select(0.0, sf2 * (-col).exp());
    K_(j, j) = sf2 + sn2;
  }
  cholesky_.factor(K_);
  const Eigen::MatrixXd& L = cholesky_.matrixL();

  Eigen::VectorXd& alpha = alpha_;
  alpha = y_;
  L.triangularView<Eigen::Lower>().solveInPlace(alpha);
  const double quadratic = alpha.squaredNorm();  // y^T K^-1 y = |L^-1 y|^2
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(alpha);
  const double value =
      -0.5 * quadratic - L.diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLog2Pi;

  if (gradient != nullptr) {
    // Lower triangle of K^-1 = L^-T L^-1 (potri), in place on a copy of L.
    K_inverse_.triangularView<Eigen::Lower>() = L;
    cholesky_inverse_in_place(K_inverse_, inverse_workspace_);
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
      auto wk = gradient_terms_.head(m);  // W_ij K_f,ij for i > j
      wk = (alpha[j] * alpha.tail(m).array() - K_inverse_.col(j).tail(m).array()) *
           K_.col(j).tail(m).array();
      g_sf_offdiag += wk.sum();
      for (int d = 0; d < kInputDim; ++d) {
        g_length[d] += (wk * (X_.col(d).tail(m).array() - X_(j, d)).square()).sum();
      }
    }
    // 1/2 * 2 (symmetry) * sum over the lower triangle * 2 half_inv_l2 = 2 sum * half_inv_l2.
    gradient->head<kInputDim>() = (2.0 * g_length * half_inv_l2).matrix();
    (*gradient)[kInputDim] = 2.0 * g_sf_offdiag + sf2 * trace_w;
    (*gradient)[kInputDim + 1] = sn2 * trace_w;
  }
  return value;
}

}  // namespace skyobs::gp
