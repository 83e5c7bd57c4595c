// SPDX-License-Identifier: MIT
#include "skyobs/slam/trajectory_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "skyobs/slam/sim3.hpp"

namespace skyobs::slam {

AlignedError absolute_trajectory_error(const std::vector<Eigen::Vector3d>& p_M,
                                       const std::vector<Eigen::Vector3d>& p_W) {
  if (p_M.size() != p_W.size() || p_M.size() < 3) {
    throw std::invalid_argument("absolute_trajectory_error: " + std::to_string(p_M.size()) +
                                " estimated and " + std::to_string(p_W.size()) +
                                " true positions, expected equal numbers, at least 3");
  }
  const long n = static_cast<long>(p_M.size());
  const Sim3 S_WM = align_sim3(p_M, p_W);  // Umeyama 1991
  AlignedError e;
  e.scale = S_WM.s;
  e.R = S_WM.R;
  e.t = S_WM.t;
  const Eigen::Matrix3d sR = e.scale * e.R;
  double sum = 0.0;
  for (long i = 0; i < n; ++i) {
    const double d =
        (sR * p_M[static_cast<std::size_t>(i)] + e.t - p_W[static_cast<std::size_t>(i)]).norm();
    sum += d * d;
    e.ate_max = std::max(e.ate_max, d);
    if (i > 0)
      e.trajectory_length +=
          (p_W[static_cast<std::size_t>(i)] - p_W[static_cast<std::size_t>(i - 1)]).norm();
  }
  e.ate_rmse = std::sqrt(sum / static_cast<double>(n));
  return e;
}

}  // namespace skyobs::slam
