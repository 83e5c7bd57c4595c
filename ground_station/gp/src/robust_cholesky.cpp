// SPDX-License-Identifier: MIT
#include "skyobs/gp/robust_cholesky.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::gp {
namespace {

// A new pivot d^2 below this fraction of its diagonal entry is rejected by append(): the
// factor would lose all precision in that row.
constexpr double kMinRelativePivot = 1e-10;  // [-]

}  // namespace

RobustCholesky::RobustCholesky(const Options& options) : options_(options) {
  if (!(options.relative_jitter > 0.0) || !(options.growth > 1.0) || options.max_attempts < 0) {
    throw std::invalid_argument("gp::RobustCholesky::Options: relative_jitter = " +
                                std::to_string(options.relative_jitter) +
                                ", growth = " + std::to_string(options.growth) +
                                ", max_attempts = " + std::to_string(options.max_attempts) +
                                ", expected > 0, > 1 and >= 0");
  }
}

double RobustCholesky::factor(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols()) {
    throw std::invalid_argument("gp::RobustCholesky::factor: matrix is " +
                                std::to_string(A.rows()) + " x " + std::to_string(A.cols()) +
                                ", expected square");
  }
  const Eigen::Index n = A.rows();
  const double diag_sum = A.diagonal().sum();
  const double scale = n > 0 && diag_sum > 0.0 ? diag_sum / static_cast<double>(n) : 1.0;
  // The strictly upper triangle of L_ is zero from here on: neither the copy of A's lower
  // triangle nor Eigen's in-place LLT<Lower> write there, nor do append and remove_leading.
  if (L_.rows() != n) L_.setZero(n, n);
  double jitter = 0.0;
  for (int attempt = 0; attempt <= options_.max_attempts; ++attempt) {
    L_.triangularView<Eigen::Lower>() = A;
    L_.diagonal().array() += jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(L_);
    // A NaN anywhere in A's lower triangle reaches the diagonal of its row of L (an entry
    // L_ij enters L_ii^2), an infinity makes a pivot fail or reaches the diagonal too: a
    // finite diagonal after success proves a finite input, and the full scan of A is
    // only needed after a failure.
    const bool success = llt.info() == Eigen::Success;
    if (success && L_.diagonal().allFinite()) {
      jitter_ = jitter;
      return jitter;
    }
    if (attempt == 0) {
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!A.col(j).tail(n - j).allFinite()) {
          L_.resize(0, 0);
          jitter_ = 0.0;
          throw std::invalid_argument("gp::RobustCholesky::factor: non-finite entry in column " +
                                      std::to_string(j) + ", expected a finite matrix");
        }
      }
    }
    jitter = options_.relative_jitter * std::pow(options_.growth, attempt) * scale;
  }
  L_.resize(0, 0);
  jitter_ = 0.0;
  throw std::runtime_error("gp::RobustCholesky::factor: " + std::to_string(n) + " x " +
                           std::to_string(n) + " matrix not positive definite even with jitter " +
                           std::to_string(jitter) + ", expected a positive semi-definite matrix");
}

bool RobustCholesky::append(const Eigen::VectorXd& a) {
  const Eigen::Index n = L_.rows();
  if (a.size() != n + 1 || !a.allFinite()) {
    throw std::invalid_argument("gp::RobustCholesky::append: column of size " +
                                std::to_string(a.size()) + ", expected " + std::to_string(n + 1) +
                                " finite entries");
  }
  const Eigen::VectorXd l = solve_l(a.head(n));
  const double a_nn = a[n] + jitter_;
  const double d2 = a_nn - l.squaredNorm();
  if (!(d2 > kMinRelativePivot * std::abs(a_nn))) return false;
  L_.conservativeResize(n + 1, n + 1);
  L_.row(n).head(n) = l.transpose();
  L_.col(n).head(n).setZero();
  L_(n, n) = std::sqrt(d2);
  return true;
}

void RobustCholesky::remove_leading(int count) {
  const int n = size();
  if (count < 0 || count > n) {
    throw std::invalid_argument(
        "gp::RobustCholesky::remove_leading: count = " + std::to_string(count) +
        ", expected in [0, " + std::to_string(n) + "]");
  }
  if (count == 0) return;
  const int m = n - count;
  Eigen::MatrixXd L22 = L_.bottomRightCorner(m, m);
  Eigen::VectorXd v(m);
  for (int k = 0; k < count; ++k) {
    v = L_.col(k).tail(m);
    cholesky_rank_one_update(L22, v);
  }
  L_ = std::move(L22);
}

Eigen::VectorXd RobustCholesky::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = solve_l(b);
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  return x;
}

Eigen::VectorXd RobustCholesky::solve_l(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = b;
  L_.triangularView<Eigen::Lower>().solveInPlace(x);
  return x;
}

double RobustCholesky::log_determinant() const {
  return 2.0 * L_.diagonal().array().log().sum();
}

void cholesky_rank_one_update(Eigen::Ref<Eigen::MatrixXd> L, Eigen::Ref<Eigen::VectorXd> v) {
  // Givens-like sweep: column k of L and v are rotated so that v_k vanishes.
  const Eigen::Index n = L.rows();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double l_kk = L(k, k);
    const double r = std::hypot(l_kk, v[k]);
    const double c = r / l_kk;
    const double s = v[k] / l_kk;
    L(k, k) = r;
    const Eigen::Index m = n - k - 1;
    if (m == 0) break;
    L.col(k).tail(m) = (L.col(k).tail(m) + s * v.tail(m)) / c;
    v.tail(m) = c * v.tail(m) - s * L.col(k).tail(m);
  }
}

}  // namespace skyobs::gp
