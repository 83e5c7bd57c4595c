// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/coverage/coverage_planner.hpp"

namespace skyobs::config {
class Section;
}

namespace skyobs::coverage {

/// The coverage part of a crop mission file (launch/missions/crop_*.yaml):
///
///   mission: crop_ring
///   area: [[x, y], ...]                     # [m] [ENU] polygon, at least 3 vertices (required)
///   coverage: {altitude: 150, airspeed: 15, overlap: 0.6, turn_radius: 40,
///              sweep_angle_deg: 0}         # sweep_angle_deg optional
///   camera: {width: 800, height: 600, hfov_deg: 61}   # the footprint of the legs
///
/// The camera section is also the camera that flies (sim/camera's read_scene_config reads
/// it from the same tree), so the footprint the planner spaces the legs for is that camera's.
struct CoverageMission {
  std::string name;
  std::vector<Eigen::Vector2d> area;
  CoverageConfig coverage;
  double airspeed = 15.0;  // [m/s] thesis 3.5.1
};

/// Reads `mission`, `area`, the `coverage` section and the footprint keys of `camera` from
/// the top of a crop mission file (the file's reader checks the keys nobody reads).
/// @throws std::invalid_argument naming the file, section and key on a missing area, a
///   malformed or out-of-range value.
CoverageMission read_coverage_mission(config::Section& top);

}  // namespace skyobs::coverage
