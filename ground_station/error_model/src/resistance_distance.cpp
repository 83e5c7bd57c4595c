// SPDX-License-Identifier: MIT
#include "skyobs/error_model/resistance_distance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "skyobs/error_model/graph_sample.hpp"

namespace skyobs::error_model {
namespace {

// A^-1 of a symmetric positive definite A from its Cholesky factor A = C C^T (C lower), the
// way LAPACK's potri does it, blocked:
//   Z = C^-1 is lower triangular, so its block column J = [j0, j0 + b) is zero above row j0
//   and solves  C[j0:, j0:] Z[j0:, J] = I[j0:, J];
//   A^-1 = Z^T Z, and the upper part of its block column J, rows [0, j0 + b), only needs the
//   rows k >= j0 of Z:  (A^-1)[0:j0+b, J] = Z[j0:, 0:j0+b]^T Z[j0:, J].
// n^3/3 multiply-adds for both steps, against n^3 for llt.solve(Identity) (two full
// triangular solves with n right-hand sides): the cost of a 500-node graph drops ~2x.
Eigen::MatrixXd spd_inverse(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  constexpr Eigen::Index kBlock = 64;          // columns per block: a few GEMM panels
  const Eigen::MatrixXd& c = llt.matrixLLT();  // C in the lower triangle
  const Eigen::Index n = c.rows();
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j0 = 0; j0 < n; j0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - j0);
    const Eigen::Index r = n - j0;
    auto zj = z.block(j0, j0, r, b);
    zj.topRows(b).setIdentity();
    c.bottomRightCorner(r, r).triangularView<Eigen::Lower>().solveInPlace(zj);
  }
  Eigen::MatrixXd inv(n, n);
  for (Eigen::Index j0 = 0; j0 < n; j0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - j0);
    const Eigen::Index r = n - j0;
    inv.block(0, j0, j0 + b, b).noalias() =
        z.bottomLeftCorner(r, j0 + b).transpose() * z.block(j0, j0, r, b);
  }
  inv.triangularView<Eigen::StrictlyLower>() = inv.transpose();
  return inv;
}

}  // namespace

ResistanceDistance::ResistanceDistance(int n, const std::vector<std::pair<int, int>>& edges,
                                       const Eigen::VectorXd& conductances)
    : n_(n), edges_(edges) {
  if (n < 2) {
    throw std::invalid_argument("ResistanceDistance: " + std::to_string(n) +
                                " nodes, expected at least 2");
  }
  if (conductances.size() != static_cast<Eigen::Index>(edges.size())) {
    throw std::invalid_argument("ResistanceDistance: " + std::to_string(conductances.size()) +
                                " conductances for " + std::to_string(edges.size()) + " edges");
  }
  std::vector<CovisibilityEdge> topology;
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n, n);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = edges[e];
    const double w = conductances(static_cast<Eigen::Index>(e));
    if (i < 0 || i >= n || j < 0 || j >= n || i == j) {
      throw std::invalid_argument(
          "ResistanceDistance: edge " + std::to_string(e) + " (" + std::to_string(i) + ", " +
          std::to_string(j) + ") expected two distinct nodes in [0, " + std::to_string(n) + ")");
    }
    if (!(std::isfinite(w) && w > 0.0)) {
      throw std::invalid_argument("ResistanceDistance: edge " + std::to_string(e) +
                                  " conductance " + std::to_string(w) +
                                  ", expected finite and > 0");
    }
    l(i, i) += w;
    l(j, j) += w;
    l(i, j) -= w;
    l(j, i) -= w;
    topology.push_back(CovisibilityEdge{i, j, Eigen::VectorXd()});
  }
  if (!is_connected(n, topology)) {
    throw std::invalid_argument("ResistanceDistance: graph of " + std::to_string(n) +
                                " nodes is disconnected; resistance is infinite between "
                                "components");
  }
  const double inv_n = 1.0 / n;
  l.array() += inv_n;  // L + J/n: positive definite for a connected graph
  const Eigen::LLT<Eigen::MatrixXd> llt(l);
  const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
  if (!(rcond >= kMinRcond)) {
    throw std::invalid_argument("ResistanceDistance: Laplacian of " + std::to_string(n) +
                                " nodes ill-conditioned (rcond " + std::to_string(rcond) +
                                ", expected >= " + std::to_string(kMinRcond) + ")");
  }
  gamma_ = spd_inverse(llt);
  gamma_.array() -= inv_n;
  gamma_ = 0.5 * (gamma_ + gamma_.transpose()).eval();  // exact symmetry
  const Eigen::VectorXd d = gamma_.diagonal();
  r_ = (-2.0 * gamma_).colwise() + d;
  r_.rowwise() += d.transpose();
  r_ = 0.5 * (r_ + r_.transpose()).eval();  // exactly symmetric (addition order differs)
  r_.diagonal().setZero();
}

Eigen::VectorXd ResistanceDistance::backward(const Eigen::MatrixXd& g) const {
  if (g.rows() != n_ || g.cols() != n_) {
    throw std::invalid_argument("ResistanceDistance::backward: dl/dR is " +
                                std::to_string(g.rows()) + " x " + std::to_string(g.cols()) +
                                ", expected " + std::to_string(n_) + " x " + std::to_string(n_));
  }
  // Symmetric G from its strict upper triangle, then M = diag(G 1) - G.
  Eigen::MatrixXd m = g.triangularView<Eigen::StrictlyUpper>();
  m += m.transpose().eval();
  const Eigen::VectorXd row_sums = m.rowwise().sum();
  m = -m;
  m.diagonal() += row_sums;
  const Eigen::MatrixXd p = gamma_ * m * gamma_;
  Eigen::VectorXd dw(static_cast<Eigen::Index>(edges_.size()));
  for (size_t e = 0; e < edges_.size(); ++e) {
    const auto [i, j] = edges_[e];
    dw(static_cast<Eigen::Index>(e)) = -(p(i, i) + p(j, j) - 2.0 * p(i, j));
  }
  return dw;
}

double ResistanceDistance::d_resistance_d_conductance(int k, int l, int edge) const {
  const auto [i, j] = edges_.at(static_cast<size_t>(edge));
  const double b = gamma_(k, i) - gamma_(k, j) - gamma_(l, i) + gamma_(l, j);
  return -b * b;
}

}  // namespace skyobs::error_model
