// SPDX-License-Identifier: MIT
#include "skyobs/slam/trajectory_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace skyobs::slam {

AlignedError absolute_trajectory_error(const std::vector<Eigen::Vector3d>& p_M,
                                       const std::vector<Eigen::Vector3d>& p_W) {
  if (p_M.size() != p_W.size() || p_M.size() < 3) {
    throw std::invalid_argument("absolute_trajectory_error: " + std::to_string(p_M.size()) +
                                " estimated and " + std::to_string(p_W.size()) +
                                " true positions, expected equal numbers, at least 3");
  }
  const long n = static_cast<long>(p_M.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (long i = 0; i < n; ++i) {
    src.col(i) = p_M[static_cast<std::size_t>(i)];
    dst.col(i) = p_W[static_cast<std::size_t>(i)];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  AlignedError e;
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  e.scale = std::cbrt(sR.determinant());
  e.R = sR / e.scale;
  e.t = T.topRightCorner<3, 1>();
  double sum = 0.0;
  for (long i = 0; i < n; ++i) {
    const double d = (sR * src.col(i) + e.t - dst.col(i)).norm();
    sum += d * d;
    e.ate_max = std::max(e.ate_max, d);
    if (i > 0) e.trajectory_length += (dst.col(i) - dst.col(i - 1)).norm();
  }
  e.ate_rmse = std::sqrt(sum / static_cast<double>(n));
  return e;
}

}  // namespace skyobs::slam
