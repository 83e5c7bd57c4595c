// SPDX-License-Identifier: MIT
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

namespace skyobs::error_model {

/// Resistance distance on a weighted graph (thesis 3.3.2) and its reverse-mode gradient.
///
///   L = A diag(w) A^T                            (thesis eq. 3.2, weighted Laplacian)
///   L+ = (L + J/n)^-1 - J/n,  J = 1 1^T           (Moore-Penrose pseudoinverse of a
///                                                  connected graph's Laplacian)
///   R_kl = (e_k - e_l)^T L+ (e_k - e_l)           (thesis eq. 3.4)
///
/// Gradient: dR_kl/dw_e = -(b_kl^T L+ b_e)^2 with b_e = e_i - e_j for edge e = (i, j). For a
/// loss  l = sum_{k<l} G_kl R_kl  (G symmetric, zero diagonal, G_kl = dl/dR_kl), this sums to
///   dl/dw_e = -b_e^T P b_e,  P = L+ M L+,  M = diag(G 1) - G,
/// one O(n^3) product instead of one per pair.
class ResistanceDistance {
 public:
  /// Reciprocal condition number of L + J/n below which the graph is refused.
  static constexpr double kMinRcond = 1e-12;

  /// Computes L+ and R for n nodes, the given edges and positive conductances.
  /// @throws std::invalid_argument on n < 2, an edge out of range or a self loop, a
  ///   conductance that is not finite and positive, a disconnected graph, or an
  ///   ill-conditioned Laplacian (rcond < kMinRcond): never NaN.
  ResistanceDistance(int n, const std::vector<std::pair<int, int>>& edges,
                     const Eigen::VectorXd& conductances);

  int num_nodes() const { return n_; }
  /// L+ (n x n).
  const Eigen::MatrixXd& laplacian_pseudoinverse() const { return gamma_; }
  /// All resistance distances, n x n, symmetric, zero diagonal.
  const Eigen::MatrixXd& resistances() const { return r_; }

  /// dl/dw for a loss l = sum_{k<l} G_kl R_kl. g: n x n; only its strict upper triangle is
  /// read (G_kl for k < l).
  Eigen::VectorXd backward(const Eigen::MatrixXd& g) const;

  /// dR_kl/dw_e = -(b_kl^T L+ b_e)^2, one pair and one edge (for tests and inspection).
  double d_resistance_d_conductance(int k, int l, int edge) const;

 private:
  int n_;
  std::vector<std::pair<int, int>> edges_;
  Eigen::MatrixXd gamma_;
  Eigen::MatrixXd r_;
};

}  // namespace skyobs::error_model
