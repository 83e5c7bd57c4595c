// SPDX-License-Identifier: MIT
#include "skyobs/gp/information_metrics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "skyobs/gp/gaussian_process.hpp"
#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::kAlgebra;

TEST(InformationMetricsTest, TAndDOptimalityEqualDenseFormulas) {
  Eigen::MatrixXd A(3, 3);
  A << 2.0, 0.5, 0.1, 0.5, 1.0, 0.2, 0.1, 0.2, 0.7;
  const double sigma_n = 0.3;
  const Eigen::MatrixXd M = A + sigma_n * sigma_n * Eigen::MatrixXd::Identity(3, 3);
  EXPECT_NEAR(t_optimality(A, sigma_n), M.inverse().trace(), kAlgebra);
  EXPECT_NEAR(d_optimality(A, sigma_n), -std::log(M.determinant()), kAlgebra);
  EXPECT_THROW(t_optimality(A, 0.0), std::invalid_argument);
  EXPECT_THROW(d_optimality(Eigen::MatrixXd::Zero(2, 3), 0.1), std::invalid_argument);
}

TEST(InformationMetricsTest, SampledPlacesAreLessInformative) {
  Hyperparameters h;
  h.length_scales << 40.0, 40.0, 20.0, 60.0;
  h.sigma_f = 1.0;
  h.sigma_n = 0.25;
  GaussianProcess gp(h);
  for (int k = 0; k < 20; ++k) gp.add_sample(Input(15.0 * k, 0.0, 800.0, k), 0.0);
  Inputs revisit(10, kInputDim);
  Inputs fresh(10, kInputDim);
  for (int k = 0; k < 10; ++k) {
    revisit.row(k) << 15.0 * k, 0.0, 800.0, 20.0 + k;
    fresh.row(k) << 15.0 * k, 500.0, 800.0, 20.0 + k;
  }
  // Smaller v is more informative (see t_optimality).
  EXPECT_LT(t_optimality(gp.conditional_covariance(fresh), h.sigma_n),
            t_optimality(gp.conditional_covariance(revisit), h.sigma_n));
  EXPECT_LT(d_optimality(gp.conditional_covariance(fresh), h.sigma_n),
            d_optimality(gp.conditional_covariance(revisit), h.sigma_n));
  // An empty model: m independent points give m / (sigma_f^2 + sigma_n^2).
  Inputs far(3, kInputDim);
  far << 0, 0, 0, 0, 1e4, 0, 0, 0, 0, 1e4, 0, 0;
  EXPECT_NEAR(t_optimality(GaussianProcess(h).conditional_covariance(far), h.sigma_n),
              3.0 / (1.0 + 0.0625), kAlgebra);
}

}  // namespace
}  // namespace skyobs::gp
