// SPDX-License-Identifier: MIT
#include "skyobs/gp/robust_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::kAlgebra;

Eigen::MatrixXd RandomSpd(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
  return A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

TEST(RobustCholeskyTest, FactorsPositiveDefiniteWithoutJitter) {
  const Eigen::MatrixXd A = RandomSpd(30, 1);
  RobustCholesky c;
  EXPECT_EQ(c.Factor(A), 0.0);
  const Eigen::MatrixXd& L = c.matrixL();
  EXPECT_LT((L * L.transpose() - A).norm(), kAlgebra * A.norm());
  EXPECT_TRUE(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
  EXPECT_NEAR(c.LogDeterminant(), std::log(A.determinant()), kAlgebra * 100);
}

TEST(RobustCholeskyTest, SingularMatrixGetsReportedJitterAndStaysFinite) {
  // Rank one: every row the same.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(20, 20, 4.0);
  RobustCholesky c;
  const double jitter = c.Factor(A);
  EXPECT_GT(jitter, 0.0);
  EXPECT_EQ(c.jitter(), jitter);
  EXPECT_TRUE(c.matrixL().allFinite());
  const Eigen::MatrixXd& L = c.matrixL();
  Eigen::MatrixXd expected = A;
  expected.diagonal().array() += jitter;
  EXPECT_LT((L * L.transpose() - expected).norm(), 1e-6 * A.norm());
  EXPECT_TRUE(c.Solve(Eigen::VectorXd::Ones(20)).allFinite());
}

TEST(RobustCholeskyTest, IndefiniteMatrixThrows) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  A(2, 2) = -5.0;
  RobustCholesky c;
  EXPECT_THROW(c.Factor(A), std::runtime_error);
}

TEST(RobustCholeskyTest, NonFiniteInputThrows) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  A(2, 1) = std::nan("");
  RobustCholesky c;
  EXPECT_THROW(c.Factor(A), std::invalid_argument);
}

TEST(RobustCholeskyTest, AppendEqualsFullFactorisation) {
  const Eigen::MatrixXd A = RandomSpd(25, 2);
  RobustCholesky incremental;
  incremental.Factor(A.topLeftCorner(10, 10));
  for (int n = 10; n < 25; ++n) {
    ASSERT_TRUE(incremental.Append(A.col(n).head(n + 1)));
  }
  RobustCholesky full;
  full.Factor(A);
  EXPECT_LT((incremental.matrixL() - full.matrixL()).norm(), kAlgebra * full.matrixL().norm());
}

TEST(RobustCholeskyTest, AppendRefusesADuplicateRow) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(2, 2, 1.0);
  A(1, 1) = 2.0;
  RobustCholesky c;
  c.Factor(A);
  Eigen::VectorXd a(3);
  a << 1.0, 2.0, 2.0;  // the new row equals row 1: the 3 x 3 matrix is singular
  EXPECT_FALSE(c.Append(a));
  EXPECT_EQ(c.size(), 2);
}

TEST(RobustCholeskyTest, RemoveLeadingEqualsRefactorOfTrailingBlock) {
  const Eigen::MatrixXd A = RandomSpd(30, 3);
  RobustCholesky c;
  c.Factor(A);
  c.RemoveLeading(7);
  RobustCholesky expected;
  expected.Factor(A.bottomRightCorner(23, 23));
  ASSERT_EQ(c.size(), 23);
  EXPECT_LT((c.matrixL() - expected.matrixL()).norm(), kAlgebra * expected.matrixL().norm());
  EXPECT_THROW(c.RemoveLeading(24), std::invalid_argument);
}

TEST(RobustCholeskyTest, RankOneUpdate) {
  const Eigen::MatrixXd A = RandomSpd(12, 4);
  Eigen::MatrixXd L = A.llt().matrixL();
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(12, -1.0, 2.0);
  const Eigen::MatrixXd expected = A + v * v.transpose();
  CholeskyRankOneUpdate(L, v);
  const Eigen::MatrixXd Lt = L.triangularView<Eigen::Lower>();
  EXPECT_LT((Lt * Lt.transpose() - expected).norm(), kAlgebra * expected.norm());
}

}  // namespace
}  // namespace skyobs::gp
