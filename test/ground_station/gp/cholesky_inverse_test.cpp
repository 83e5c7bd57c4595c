// SPDX-License-Identifier: MIT
#include "skyobs/gp/cholesky_inverse.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::kAlgebra;

Eigen::MatrixXd random_lower_factor(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
  const Eigen::MatrixXd spd = A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  return spd.llt().matrixL();
}

// Sizes around the recursion's base block (32) and its splits, odd and even.
const int kSizes[] = {1, 2, 7, 31, 32, 33, 64, 65, 100, 257};

TEST(CholeskyInverseTest, TriangularInverseEqualsDenseSolve) {
  for (const int n : kSizes) {
    const Eigen::MatrixXd L = random_lower_factor(n, 10 + n);
    Eigen::MatrixXd U = L;
    invert_lower_triangular_in_place(U);
    const Eigen::MatrixXd expected =
        L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
    EXPECT_LT((U - expected).norm(), kAlgebra * expected.norm()) << "n = " << n;
  }
}

TEST(CholeskyInverseTest, InverseEqualsDenseInverseOnTheLowerTriangle) {
  for (const int n : kSizes) {
    const Eigen::MatrixXd L = random_lower_factor(n, 20 + n);
    const Eigen::MatrixXd expected = (L * L.transpose()).inverse();
    Eigen::MatrixXd X = L;
    Eigen::MatrixXd workspace(n - n / 2, n / 2);
    cholesky_inverse_in_place(X, workspace);
    const Eigen::MatrixXd lower = X.triangularView<Eigen::Lower>();
    const Eigen::MatrixXd expected_lower = expected.triangularView<Eigen::Lower>();
    EXPECT_LT((lower - expected_lower).norm(), kAlgebra * expected.norm()) << "n = " << n;
  }
}

TEST(CholeskyInverseTest, StrictlyUpperTriangleIsNeitherReadNorWritten) {
  const int n = 77;
  const Eigen::MatrixXd L = random_lower_factor(n, 3);
  Eigen::MatrixXd clean = L;
  Eigen::MatrixXd dirty = L;
  dirty.triangularView<Eigen::StrictlyUpper>().setConstant(-123.0);
  Eigen::MatrixXd workspace(n, n);  // larger than needed is fine
  cholesky_inverse_in_place(clean, workspace);
  cholesky_inverse_in_place(dirty, workspace);
  EXPECT_TRUE(
      (dirty.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().array() == -123.0).count() ==
      n * (n - 1) / 2);
  const Eigen::MatrixXd a = clean.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd b = dirty.triangularView<Eigen::Lower>();
  EXPECT_EQ(a, b);  // same bits
}

TEST(CholeskyInverseTest, WorksOnBlocksOfALargerMatrix) {
  const int n = 50;
  const Eigen::MatrixXd L = random_lower_factor(n, 4);
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + 9, n + 5);
  big.block(6, 2, n, n) = L;
  Eigen::MatrixXd workspace(n - n / 2, n / 2);
  cholesky_inverse_in_place(big.block(6, 2, n, n), workspace);
  Eigen::MatrixXd X = L;
  cholesky_inverse_in_place(X, workspace);
  const Eigen::MatrixXd in_block = big.block(6, 2, n, n).triangularView<Eigen::Lower>();
  const Eigen::MatrixXd alone = X.triangularView<Eigen::Lower>();
  EXPECT_EQ(in_block, alone);
  EXPECT_TRUE(big.topRows(6).isZero(0.0));
  EXPECT_TRUE(big.leftCols(2).isZero(0.0));
}

TEST(CholeskyInverseTest, RejectsBadSizes) {
  Eigen::MatrixXd rectangular(4, 3);
  Eigen::MatrixXd workspace(2, 2);
  EXPECT_THROW(cholesky_inverse_in_place(rectangular, workspace), std::invalid_argument);
  EXPECT_THROW(invert_lower_triangular_in_place(rectangular), std::invalid_argument);
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(9, 9);
  Eigen::MatrixXd small(4, 4);  // needs 5 x 4
  EXPECT_THROW(cholesky_inverse_in_place(L, small), std::invalid_argument);
  EXPECT_THROW(lower_transpose_times_lower_in_place(L, small), std::invalid_argument);
  Eigen::MatrixXd enough(5, 4);
  EXPECT_NO_THROW(cholesky_inverse_in_place(L, enough));
  EXPECT_TRUE(L.isIdentity(0.0));
}

}  // namespace
}  // namespace skyobs::gp
