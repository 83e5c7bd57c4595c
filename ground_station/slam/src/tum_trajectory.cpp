// SPDX-License-Identifier: MIT
#include "skyobs/slam/tum_trajectory.hpp"

#include <cstdio>

namespace skyobs::slam {

void write_tum(std::ostream& out, const std::vector<StampedPose>& poses) {
  char line[256];
  for (const StampedPose& p : poses) {
    Eigen::Quaterniond q(p.X_MC.linear());
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const Eigen::Vector3d& t = p.X_MC.translation();
    std::snprintf(line, sizeof line, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
                  static_cast<double>(p.utime) * 1e-6, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(),
                  q.w());
    out << line;
  }
}

}  // namespace skyobs::slam
