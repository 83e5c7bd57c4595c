// SPDX-License-Identifier: MIT
#include "skyobs/gp/robust_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>
#include <random>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::kAlgebra;

Eigen::MatrixXd random_spd(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
  return A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

TEST(RobustCholeskyTest, FactorsPositiveDefiniteWithoutJitter) {
  const Eigen::MatrixXd A = random_spd(30, 1);
  RobustCholesky c;
  EXPECT_EQ(c.factor(A), 0.0);
  const Eigen::MatrixXd& L = c.matrixL();
  EXPECT_LT((L * L.transpose() - A).norm(), kAlgebra * A.norm());
  EXPECT_TRUE(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
  EXPECT_NEAR(c.log_determinant(), std::log(A.determinant()), kAlgebra * 100);
}

TEST(RobustCholeskyTest, SingularMatrixGetsReportedJitterAndStaysFinite) {
  // Rank one: every row the same.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(20, 20, 4.0);
  RobustCholesky c;
  const double jitter = c.factor(A);
  EXPECT_GT(jitter, 0.0);
  EXPECT_EQ(c.jitter(), jitter);
  EXPECT_TRUE(c.matrixL().allFinite());
  const Eigen::MatrixXd& L = c.matrixL();
  Eigen::MatrixXd expected = A;
  expected.diagonal().array() += jitter;
  EXPECT_LT((L * L.transpose() - expected).norm(), 1e-6 * A.norm());
  EXPECT_TRUE(c.solve(Eigen::VectorXd::Ones(20)).allFinite());
}

TEST(RobustCholeskyTest, IndefiniteMatrixThrows) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  A(2, 2) = -5.0;
  RobustCholesky c;
  EXPECT_THROW(c.factor(A), std::runtime_error);
}

TEST(RobustCholeskyTest, NonFiniteInputThrows) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  A(2, 1) = std::nan("");
  RobustCholesky c;
  EXPECT_THROW(c.factor(A), std::invalid_argument);
}

// factor() scans A for non-finite entries only after a failed factorisation, or when the
// factor's diagonal is not finite: every kind of bad entry must still be caught, in the
// unblocked (small) and the blocked (large) paths of Eigen's LLT.
TEST(RobustCholeskyTest, EveryNonFiniteEntryThrows) {
  for (const int n : {5, 200}) {
    const Eigen::MatrixXd good = random_spd(n, 7);
    const double inf = std::numeric_limits<double>::infinity();
    struct Bad {
      int i, j;
      double value;
    };
    for (const Bad& bad :
         {Bad{n - 1, 0, std::nan("")}, Bad{n / 2, n / 3, inf}, Bad{n - 1, n - 2, -inf},
          Bad{n / 2, n / 2, inf}, Bad{0, 0, std::nan("")}, Bad{n - 1, n - 1, -inf}}) {
      Eigen::MatrixXd A = good;
      A(bad.i, bad.j) = bad.value;
      RobustCholesky c;
      EXPECT_THROW(c.factor(A), std::invalid_argument)
          << "n = " << n << ", A(" << bad.i << ", " << bad.j << ") = " << bad.value;
    }
    // The strictly upper triangle is not read.
    Eigen::MatrixXd A = good;
    A(0, n - 1) = std::nan("");
    RobustCholesky c;
    EXPECT_EQ(c.factor(A), 0.0);
  }
}

TEST(RobustCholeskyTest, RefactoringKeepsTheUpperTriangleZero) {
  RobustCholesky c;
  c.factor(random_spd(40, 8));
  c.factor(Eigen::MatrixXd::Constant(40, 40, 4.0));  // jittered retries on the same storage
  EXPECT_GT(c.jitter(), 0.0);
  EXPECT_TRUE(c.matrixL().triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
  const Eigen::MatrixXd A = random_spd(40, 9);
  c.factor(A);
  EXPECT_EQ(c.jitter(), 0.0);
  EXPECT_TRUE(c.matrixL().triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
  EXPECT_LT((c.matrixL() * c.matrixL().transpose() - A).norm(), kAlgebra * A.norm());
}

TEST(RobustCholeskyTest, AppendEqualsFullFactorisation) {
  const Eigen::MatrixXd A = random_spd(25, 2);
  RobustCholesky incremental;
  incremental.factor(A.topLeftCorner(10, 10));
  for (int n = 10; n < 25; ++n) {
    ASSERT_TRUE(incremental.append(A.col(n).head(n + 1)));
  }
  RobustCholesky full;
  full.factor(A);
  EXPECT_LT((incremental.matrixL() - full.matrixL()).norm(), kAlgebra * full.matrixL().norm());
}

TEST(RobustCholeskyTest, AppendRefusesADuplicateRow) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(2, 2, 1.0);
  A(1, 1) = 2.0;
  RobustCholesky c;
  c.factor(A);
  Eigen::VectorXd a(3);
  a << 1.0, 2.0, 2.0;  // the new row equals row 1: the 3 x 3 matrix is singular
  EXPECT_FALSE(c.append(a));
  EXPECT_EQ(c.size(), 2);
}

TEST(RobustCholeskyTest, RemoveLeadingEqualsRefactorOfTrailingBlock) {
  const Eigen::MatrixXd A = random_spd(30, 3);
  RobustCholesky c;
  c.factor(A);
  c.remove_leading(7);
  RobustCholesky expected;
  expected.factor(A.bottomRightCorner(23, 23));
  ASSERT_EQ(c.size(), 23);
  EXPECT_LT((c.matrixL() - expected.matrixL()).norm(), kAlgebra * expected.matrixL().norm());
  EXPECT_THROW(c.remove_leading(24), std::invalid_argument);
}

TEST(RobustCholeskyTest, RankOneUpdate) {
  const Eigen::MatrixXd A = random_spd(12, 4);
  Eigen::MatrixXd L = A.llt().matrixL();
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(12, -1.0, 2.0);
  const Eigen::MatrixXd expected = A + v * v.transpose();
  cholesky_rank_one_update(L, v);
  const Eigen::MatrixXd Lt = L.triangularView<Eigen::Lower>();
  EXPECT_LT((Lt * Lt.transpose() - expected).norm(), kAlgebra * expected.norm());
}

}  // namespace
}  // namespace skyobs::gp
