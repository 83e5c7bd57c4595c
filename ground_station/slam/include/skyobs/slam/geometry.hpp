// SPDX-License-Identifier: MIT
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skyobs::slam {

/// Linear (DLT) triangulation of one point seen along the normalised rays x1 = (x, y, 1)
/// in camera 1 and x2 in camera 2, X_C2C1 the pose of camera 1 in camera 2. Each view gives
/// two rows of A X = 0,  A = [x P3 - P1; y P3 - P2]  (P the rows of [R|t]), solved by SVD
/// (Hartley & Zisserman 12.2). Returns p_C1, or nothing when the point is at infinity.
std::optional<Eigen::Vector3d> triangulate(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                           const Eigen::Isometry3d& X_C2C1);

/// [rad] Angle at p between the rays from the two camera centres c1 and c2.
double parallax(const Eigen::Vector3d& p, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2);

/// Isometry from a rotation and a translation.
Eigen::Isometry3d make_isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

}  // namespace skyobs::slam
