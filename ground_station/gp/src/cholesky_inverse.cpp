// SPDX-License-Identifier: MIT
#include "skyobs/gp/cholesky_inverse.hpp"

#include <stdexcept>
#include <string>

namespace skyobs::gp {
namespace {

// Blocks up to this size end the recursion, computed through a fixed-capacity (stack)
// matrix: below it, Eigen's blocked kernels cost more in set-up than they save (32 is the
// fastest of 16, 32 and 64: docs/results/slam_tuning.md).
constexpr Eigen::Index kBaseSize = 32;
using BaseBlock =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kBaseSize, kBaseSize>;

void check_square(const Eigen::Ref<Eigen::MatrixXd>& A, const char* where) {
  if (A.rows() != A.cols()) {
    throw std::invalid_argument(std::string("gp::") + where + ": matrix is " +
                                std::to_string(A.rows()) + " x " + std::to_string(A.cols()) +
                                ", expected square");
  }
}

void check_workspace(Eigen::Index n, const Eigen::Ref<Eigen::MatrixXd>& workspace,
                     const char* where) {
  const Eigen::Index rows = n - n / 2;
  const Eigen::Index cols = n / 2;
  if (workspace.rows() < rows || workspace.cols() < cols) {
    throw std::invalid_argument(std::string("gp::") + where + ": workspace is " +
                                std::to_string(workspace.rows()) + " x " +
                                std::to_string(workspace.cols()) + ", expected at least " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  }
}

void invert_lower(Eigen::Ref<Eigen::MatrixXd> L) {
  const Eigen::Index n = L.rows();
  if (n <= kBaseSize) {
    BaseBlock inverse = BaseBlock::Identity(n, n);
    L.triangularView<Eigen::Lower>().solveInPlace(inverse);
    L.triangularView<Eigen::Lower>() = inverse;
    return;
  }
  const Eigen::Index n1 = n / 2;
  const Eigen::Index n2 = n - n1;
  auto B = L.bottomLeftCorner(n2, n1);
  L.topLeftCorner(n1, n1).triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(B);
  L.bottomRightCorner(n2, n2).triangularView<Eigen::Lower>().solveInPlace(B);
  B = -B;
  invert_lower(L.topLeftCorner(n1, n1));
  invert_lower(L.bottomRightCorner(n2, n2));
}

void lower_transpose_times_lower(Eigen::Ref<Eigen::MatrixXd> U,
                                 Eigen::Ref<Eigen::MatrixXd> workspace) {
  const Eigen::Index n = U.rows();
  if (n <= kBaseSize) {
    const BaseBlock lower = U.triangularView<Eigen::Lower>();
    BaseBlock product(n, n);
    product.noalias() = lower.transpose() * lower;
    U.triangularView<Eigen::Lower>() = product;
    return;
  }
  const Eigen::Index n1 = n / 2;
  const Eigen::Index n2 = n - n1;
  auto A = U.topLeftCorner(n1, n1);
  auto B = U.bottomLeftCorner(n2, n1);
  auto C = U.bottomRightCorner(n2, n2);
  lower_transpose_times_lower(A, workspace);
  A.selfadjointView<Eigen::Lower>().rankUpdate(B.transpose());  // A^T A + B^T B
  auto CtB = workspace.topLeftCorner(n2, n1);
  CtB.noalias() = C.transpose().triangularView<Eigen::Upper>() * B;
  B = CtB;
  lower_transpose_times_lower(C, workspace);
}

}  // namespace

void invert_lower_triangular_in_place(Eigen::Ref<Eigen::MatrixXd> L) {
  check_square(L, "InvertLowerTriangularInPlace");
  invert_lower(L);
}

void lower_transpose_times_lower_in_place(Eigen::Ref<Eigen::MatrixXd> U,
                                          Eigen::Ref<Eigen::MatrixXd> workspace) {
  check_square(U, "LowerTransposeTimesLowerInPlace");
  check_workspace(U.rows(), workspace, "LowerTransposeTimesLowerInPlace");
  lower_transpose_times_lower(U, workspace);
}

void cholesky_inverse_in_place(Eigen::Ref<Eigen::MatrixXd> L,
                               Eigen::Ref<Eigen::MatrixXd> workspace) {
  check_square(L, "CholeskyInverseInPlace");
  check_workspace(L.rows(), workspace, "CholeskyInverseInPlace");
  invert_lower(L);
  lower_transpose_times_lower(L, workspace);
}

}  // namespace skyobs::gp
