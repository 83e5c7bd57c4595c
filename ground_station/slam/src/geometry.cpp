// SPDX-License-Identifier: MIT
#include "skyobs/slam/geometry.hpp"

#include <cmath>

#include <Eigen/SVD>

namespace skyobs::slam {

std::optional<Eigen::Vector3d> triangulate(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                           const Eigen::Isometry3d& X_C2C1) {
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
  P1.leftCols<3>().setIdentity();
  const Eigen::Matrix<double, 3, 4> P2 = X_C2C1.matrix().topRows<3>();
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() / x2.z() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() / x2.z() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X(3)) < 1e-12 * X.head<3>().norm() || X(3) == 0.0) return std::nullopt;
  const Eigen::Vector3d p = X.head<3>() / X(3);
  if (!p.allFinite()) return std::nullopt;
  return p;
}

double parallax(const Eigen::Vector3d& p, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2) {
  const Eigen::Vector3d a = p - c1, b = p - c2;
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

Eigen::Isometry3d make_isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t;
  return X;
}

}  // namespace skyobs::slam
