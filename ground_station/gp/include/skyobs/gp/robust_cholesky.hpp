// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::gp {

/// Cholesky factor A + j I = L L^T of a symmetric positive semi-definite matrix, with the
/// smallest jitter j of an escalating sequence that makes the factorisation succeed.
///
/// GP covariance matrices of 1 Hz samples along a flight path, or with a tiny sigma_n, are
/// positive definite in exact arithmetic but not in double precision. Then
///   j = 0, then j_k = relative_jitter * growth^k * mean(diag(A)), k = 0, 1, ...
/// is tried until the factorisation succeeds; the jitter used is reported by jitter().
/// Only the lower triangle of A is read. The factor is kept up to date under row appends
/// (O(n^2)) and removal of leading rows and columns (O(k n^2)).
class RobustCholesky {
 public:
  struct Options {
    double relative_jitter = 1e-12;  ///< [-] first jitter, relative to mean(diag(A))
    double growth = 10.0;            ///< [-] factor between successive jitters
    int max_attempts = 12;           ///< [-] jitters tried after j = 0 (up to 1e-1 relative)
  };

  RobustCholesky() = default;
  explicit RobustCholesky(const Options& options);

  /// Factors A + j I. Returns the jitter j used (0 when A is numerically positive definite).
  /// @throws std::invalid_argument if A is not square or has a non-finite entry in its lower
  ///         triangle; std::runtime_error if no jitter of the sequence makes it positive
  ///         definite (A is then indefinite, not just ill-conditioned).
  double factor(const Eigen::MatrixXd& A);

  /// Appends a row and column to A: a = [A(old, new); A(new, new)], of size n + 1. The
  /// current jitter is added to the new diagonal entry. O(n^2).
  /// Returns false, and leaves the factor unchanged, when the new pivot is not safely
  /// positive (the new sample duplicates old ones): the caller then refactors the whole
  /// matrix with factor(), which escalates the jitter.
  bool append(const Eigen::VectorXd& a);

  /// Drops the first `count` rows and columns of A. The factor of the trailing block is the
  /// trailing block of L updated by the `count` rank-one terms of the dropped columns:
  /// A22 = L21 L21^T + L22 L22^T. O(count n^2). @pre 0 <= count <= size().
  void remove_leading(int count);

  int size() const { return static_cast<int>(L_.rows()); }
  double jitter() const { return jitter_; }
  /// The lower-triangular factor L (its strictly upper triangle is zero).
  const Eigen::MatrixXd& matrixL() const { return L_; }

  /// x = (A + jI)^-1 b.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// L^-1 b.
  Eigen::VectorXd solve_l(const Eigen::VectorXd& b) const;
  /// log det(A + j I) = 2 sum log L_ii.
  double log_determinant() const;

 private:
  Options options_;
  Eigen::MatrixXd L_;
  double jitter_ = 0.0;
};

/// L' with L' L'^T = L L^T + v v^T, in place on the lower triangle of L (O(n^2)); v is
/// overwritten. @pre L lower triangular with positive diagonal, v.size() == L.rows().
void cholesky_rank_one_update(Eigen::Ref<Eigen::MatrixXd> L, Eigen::Ref<Eigen::VectorXd> v);

}  // namespace skyobs::gp
