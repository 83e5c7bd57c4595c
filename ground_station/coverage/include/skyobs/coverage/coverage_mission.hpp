// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/coverage/coverage_planner.hpp"

namespace skyobs::coverage {

/// The coverage part of a crop mission file (launch/missions/crop_*.yaml):
///
///   mission: crop_ring
///   area: [[x, y], ...]                     # [m] [ENU] polygon
///   coverage: {altitude: 150, airspeed: 15, overlap: 0.6, turn_radius: 40,
///              sweep_angle_deg: 0}         # sweep_angle_deg optional
///   camera: {width: 800, height: 600, hfov_deg: 61}   # the footprint of the legs
///
/// The camera and ground sections are read by sim/camera (load_scene_config) from the same
/// file, so the footprint the planner spaces the legs for is the camera that flies.
struct CoverageMission {
  std::string name;
  std::vector<Eigen::Vector2d> area;
  CoverageConfig coverage;
  double airspeed = 15.0;  // [m/s] thesis 3.5.1
};

/// @throws std::runtime_error naming the file and key on a missing or bad value.
CoverageMission load_coverage_mission(const std::string& path);

}  // namespace skyobs::coverage
