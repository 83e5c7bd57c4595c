// SPDX-License-Identifier: MIT
#include "skyobs/gp/se_ard_kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::kExact;

Hyperparameters some() {
  Hyperparameters h;
  h.length_scales << 10.0, 20.0, 5.0, 30.0;
  h.sigma_f = 1.5;
  h.sigma_n = 0.2;
  return h;
}

TEST(SeArdKernelTest, ValueOfEquation13) {
  const SeArdKernel k(some());
  const Input a(1.0, 2.0, 3.0, 4.0);
  const Input b(11.0, -18.0, 8.0, 34.0);
  // Each coordinate one length scale apart: r^2 = 4.
  EXPECT_NEAR(k(a, b), 2.25 * std::exp(-2.0), kExact);
  EXPECT_EQ(k(a, b), k(b, a));
  EXPECT_EQ(k(a, a), k.prior_variance());
  EXPECT_EQ(k.prior_variance(), 2.25);
  EXPECT_NEAR(k.noise_variance(), 0.04, kExact);
}

TEST(SeArdKernelTest, MatrixAndColumnAgreeWithPointwiseValues) {
  const SeArdKernel k(some());
  Inputs A(3, kInputDim);
  A << 0, 0, 0, 0, 5, 5, 5, 5, -3, 10, 2, 7;
  Inputs B(2, kInputDim);
  B << 1, 1, 1, 1, 20, 0, 0, 40;
  const Eigen::MatrixXd K = k.matrix(A, B);
  ASSERT_EQ(K.rows(), 3);
  ASSERT_EQ(K.cols(), 2);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(K(i, j), k(A.row(i).transpose(), B.row(j).transpose()), kExact);
    }
  }
  EXPECT_EQ(k.column(A, B.row(1).transpose()), K.col(1));
}

TEST(SeArdKernelTest, FarPairsAreExactlyZero) {
  // Beyond r^2 / 2 = kMaxHalfSquaredDistance the kernel is truncated to 0 (no subnormals).
  const SeArdKernel k(some());
  const double edge = std::sqrt(2.0 * kMaxHalfSquaredDistance) * 10.0;  // along x, l_x = 10
  EXPECT_GT(k(Input::Zero(), Input(edge * 0.999, 0, 0, 0)), 0.0);
  EXPECT_EQ(k(Input::Zero(), Input(edge * 1.001, 0, 0, 0)), 0.0);
  Inputs far(1, kInputDim);
  far << 1e3, 0, 0, 0;
  EXPECT_EQ(k.column(far, Input::Zero())[0], 0.0);
}

TEST(SeArdKernelTest, RejectsNonPositiveHyperparameters) {
  Hyperparameters h = some();
  h.length_scales[2] = 0.0;
  EXPECT_THROW(SeArdKernel{h}, std::invalid_argument);
  h = some();
  h.sigma_n = -1.0;
  EXPECT_THROW(SeArdKernel{h}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
