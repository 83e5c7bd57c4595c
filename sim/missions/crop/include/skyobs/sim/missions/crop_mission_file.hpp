// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/coverage/coverage_mission.hpp"
#include "skyobs/firmware/aircraft_params.hpp"
#include "skyobs/sim/camera/scene_config.hpp"
#include "skyobs/sim/gusts/von_karman_gusts.hpp"
#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::mission {

/// A crop mission file (launch/missions/crop_*.yaml), parsed once and read whole, each
/// section by the reader of its part:
///
///   mission, area, coverage, camera   coverage::read_coverage_mission (the camera's
///                                     footprint) and sim::camera::read_scene_config
///   ground                            sim::camera::read_scene_config
///   seed                              here: the mission seed, from which the gusts are
///                                     drawn (integer >= 0, default 1)
///   gusts                             sim::gusts::read_gust_params
///   aircraft                          firmware::read_aircraft_params
///   slam                              read_crop_slam_config
///
/// `area` is required; every other key is optional. A key none of them reads is an error.
struct CropMissionFile {
  std::string path;
  std::uint64_t seed = 1;
  coverage::CoverageMission mission;
  sim::camera::SceneConfig scene;
  sim::gusts::VonKarmanParams gusts;  ///< at the coverage altitude
  firmware::AircraftParams aircraft;
  slam::SlamConfig slam;  ///< with the scene's camera
};

/// Reads the top of a crop mission file (the caller checks that every key was read).
/// @throws std::invalid_argument naming the file, the section and the key.
CropMissionFile read_crop_mission_file(config::Section& top);

/// Reads the crop mission file at `path`.
/// @throws std::invalid_argument naming the file, the section and the key when the file
///   cannot be read, a required key is missing, or a key is unknown, malformed or out of
///   range.
CropMissionFile load_crop_mission_file(const std::string& path);

}  // namespace skyobs::mission
