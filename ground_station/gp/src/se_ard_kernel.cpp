// SPDX-License-Identifier: MIT
#include "skyobs/gp/se_ard_kernel.hpp"

#include <cmath>

namespace skyobs::gp {

SeArdKernel::SeArdKernel(const Hyperparameters& hyperparameters)
    : hyperparameters_(hyperparameters) {
  hyperparameters.to_log();  // validates
  inverse_squared_length_scales_ = hyperparameters.length_scales.array().square().inverse();
}

double SeArdKernel::operator()(const Input& a, const Input& b) const {
  const double half_r2 =
      0.5 * ((a - b).array().square() * inverse_squared_length_scales_.array()).sum();
  return half_r2 > kMaxHalfSquaredDistance ? 0.0 : prior_variance() * std::exp(-half_r2);
}

Eigen::MatrixXd SeArdKernel::matrix(const Inputs& A, const Inputs& B) const {
  Eigen::MatrixXd K(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j) K.col(j) = column(A, B.row(j).transpose());
  return K;
}

Eigen::VectorXd SeArdKernel::column(const Inputs& A, const Input& b) const {
  Eigen::ArrayXd r2 = Eigen::ArrayXd::Zero(A.rows());
  for (int d = 0; d < kInputDim; ++d) {
    r2 += (A.col(d).array() - b[d]).square() * inverse_squared_length_scales_[d];
  }
  const Eigen::ArrayXd half_r2 = 0.5 * r2;
  return (half_r2 > kMaxHalfSquaredDistance)
      .select(0.0, prior_variance() * (-half_r2).exp())
      .matrix();
}

}  // namespace skyobs::gp
