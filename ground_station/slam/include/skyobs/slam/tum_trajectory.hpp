// SPDX-License-Identifier: MIT
#pragma once

#include <ostream>
#include <vector>

#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::slam {

/// Writes poses in the TUM RGB-D format that evo reads (`evo_ape tum truth.txt est.txt`):
/// one line per pose, "t x y z qx qy qz qw", t in seconds (utime / 1e6), the position and the
/// unit quaternion (qw >= 0) of the camera in the trajectory's frame, 9 significant digits.
void write_tum(std::ostream& out, const std::vector<StampedPose>& poses);

}  // namespace skyobs::slam
